# Every third-party dependency, found once, all from Debian 12 packages
# (scripts/install-deps.sh installs them). Nothing is downloaded at build time.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Debian's libzip CMake config references tools from other packages (zipcmp);
# pkg-config is reliable.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
add_library(libzip::zip ALIAS PkgConfig::LIBZIP)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(bml_random123 INTERFACE)
target_include_directories(bml_random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})

# Heavy dependencies: only the modules that need them link them, privately
# where possible, so their headers stay out of public faces.
find_package(mujoco REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io kdtree search filters segmentation sample_consensus)
find_package(Torch REQUIRED)
# The other dependencies use the C++11 string ABI; a LibTorch built with the old one cannot link with them.
if(TORCH_CXX_FLAGS MATCHES "_GLIBCXX_USE_CXX11_ABI=0")
  message(FATAL_ERROR "LibTorch in ${Torch_DIR} uses the pre-C++11 ABI (${TORCH_CXX_FLAGS}); "
                      "use a cxx11-ABI LibTorch (-DCMAKE_PREFIX_PATH=<libtorch>)")
endif()
message(STATUS "LibTorch ${Torch_VERSION} in ${Torch_DIR}")
find_package(benchmark REQUIRED)
if(BML_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# PCL's exported include and link variables, wrapped as one target.
add_library(bml_pcl INTERFACE)
target_include_directories(bml_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(bml_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(bml_pcl INTERFACE ${PCL_DEFINITIONS})

# LibTorch's variables as one target; headers are treated as system headers.
add_library(bml_torch INTERFACE)
target_include_directories(bml_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
target_link_libraries(bml_torch INTERFACE ${TORCH_LIBRARIES})
