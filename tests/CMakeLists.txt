# Test support: shared-data lookup, scratch directories and child processes.
add_library(bml_testsupport STATIC support/src/shared_data.cpp support/src/process.cpp)
add_library(bml::testsupport ALIAS bml_testsupport)
target_include_directories(bml_testsupport PUBLIC support/include)
target_link_libraries(bml_testsupport PUBLIC GTest::gtest)
target_compile_definitions(bml_testsupport PRIVATE BML_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One folder per module, mirroring the sources.
foreach(module ${BML_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
