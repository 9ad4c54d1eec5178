# Helpers that give every module the same shape: one library per folder,
# a public header folder (<module>/include/bml/<module>/), private sources,
# and tests that mirror the sources under tests/<module>/.

# Compile flags shared by all first-party targets.
function(bml_apply_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wshadow=local)
  endif()
  if(BML_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# bml_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target bml_<name> (alias bml::<name>) from <module>/src with the
# public face <module>/include. Module dependencies are checked against
# BML_MODULE_ORDER so that no module can link one that depends on it.
function(bml_add_module name)
  cmake_parse_arguments(M "" "DIR" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT M_DIR)
    set(M_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  add_library(bml_${name} STATIC ${M_SOURCES})
  add_library(bml::${name} ALIAS bml_${name})
  target_include_directories(bml_${name} PUBLIC ${M_DIR}/include PRIVATE ${M_DIR}/src)
  target_compile_features(bml_${name} PUBLIC cxx_std_17)
  set_target_properties(bml_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(bml_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  bml_apply_warnings(bml_${name})
  bml_check_layering(${name} ${M_PUBLIC_DEPS} ${M_PRIVATE_DEPS})
endfunction()

# Refuse a link from a module to one that sits above it in BML_MODULE_ORDER.
function(bml_check_layering name)
  list(FIND BML_MODULE_ORDER ${name} self_rank)
  if(self_rank EQUAL -1)
    message(FATAL_ERROR "module '${name}' is missing from BML_MODULE_ORDER")
  endif()
  foreach(dep ${ARGN})
    if(dep MATCHES "^bml::(.+)$")
      list(FIND BML_MODULE_ORDER ${CMAKE_MATCH_1} dep_rank)
      if(dep_rank EQUAL -1 OR NOT dep_rank LESS self_rank)
        message(FATAL_ERROR "layering: module '${name}' may not depend on '${CMAKE_MATCH_1}' "
                            "(order: ${BML_MODULE_ORDER})")
      endif()
    endif()
  endforeach()
endfunction()

# bml_add_test(<file.cpp> LIBS ... [LABELS unit|integration|regression|slow] [TIMEOUT s])
# One GoogleTest executable per test file, named after the file; every test
# case becomes its own CTest entry carrying the labels.
function(bml_add_test file)
  cmake_parse_arguments(T "" "TIMEOUT" "LIBS;LABELS" ${ARGN})
  get_filename_component(stem ${file} NAME_WE)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REPLACE "/" "_" prefix "${rel}")
  set(exe "${prefix}_${stem}")
  add_executable(${exe} ${file})
  target_link_libraries(${exe} PRIVATE ${T_LIBS} bml::testsupport GTest::gtest GTest::gtest_main)
  bml_apply_warnings(${exe})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Sanitized code runs several times slower.
  if(BML_SANITIZE)
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 4")
  endif()
  gtest_discover_tests(${exe}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
               # One variable only: list values are split here; the build tree is compiled into
               # bml_testsupport (binary_dir()).
               ENVIRONMENT "BML_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 120)
endfunction()
