cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's config pulls VTK, whose MPI::MPI_C target needs it.
project(bmlicap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(BML_WERROR "Treat compiler warnings as errors" OFF)
option(BML_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BML_BUILD_TESTS "Build the tests" ON)
option(BML_FUZZ "Build libFuzzer targets (needs clang)" OFF)

find_program(BML_CCACHE ccache)
if(BML_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${BML_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${BML_CCACHE})
endif()

if(BML_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BML_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BML_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(BmlDependencies)
include(BmlModule)

# The layering, lowest first: a module may link only modules to its left.
set(BML_MODULE_ORDER core bodies bodies_torch sensors scenes dataset sim capture capture_torch eval)

# Module folders to build, lowest first; a partial list builds a slice of the tree
# (e.g. -DBML_MODULES="core;sensors" while other modules are mid-change).
set(BML_MODULES core bodies sensors scenes sim capture eval CACHE STRING "Module folders to build")
foreach(module ${BML_MODULES})
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(BML_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(BML_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
