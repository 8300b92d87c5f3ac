cmake_minimum_required(VERSION 3.22)
project(gapf VERSION 0.1.0 LANGUAGES CXX)

# gapf: aerial frames -> obstacle map -> G-APF flight path.
# One library target per module (gapf::world, gapf::planning, gapf::detect, gapf::mapping);
# executables live only in pipeline/ and tools/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAPF_BUILD_TESTS "Build the test suite" ON)
option(GAPF_BUILD_BENCHMARKS "Build tools/bench (needs OMPL and Google Benchmark)" ON)

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(gapf_warnings INTERFACE)
target_compile_options(gapf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
  -Wno-restrict)  # GCC 12 false positives inside libstdc++ string code
add_library(gapf::warnings ALIAS gapf_warnings)

include(GNUInstallDirs)
include(cmake/GapfModule.cmake)  # gapf_add_module(): one library per module, installed and exported

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(dynamicEDT3D REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)  # Debian ships only a Find module
find_package(GeographicLib REQUIRED)
find_package(Threads REQUIRED)

# Testing is enabled before the modules so that tools/ (processed before tests/) can register
# its own tests with CTest.
if(GAPF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(planning)
add_subdirectory(detect)
add_subdirectory(mapping)
add_subdirectory(pipeline)
add_subdirectory(tools)
include(cmake/GapfInstall.cmake)  # install(), gapfConfig.cmake, CPack .deb (README "Install")

if(GAPF_BUILD_TESTS)
  add_subdirectory(tests)
endif()
