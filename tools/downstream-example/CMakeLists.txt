# A project outside gapf that uses the installed gapf: find_package(gapf) and the exported targets.
# Not part of gapf's own build (tools/CMakeLists.txt skips this folder); tools/setup/check-install.sh
# installs gapf to a temporary prefix and builds this against it:
#   cmake -S tools/downstream-example -B /tmp/ex -DCMAKE_PREFIX_PATH=<prefix> && cmake --build /tmp/ex
cmake_minimum_required(VERSION 3.22)
project(gapf_downstream_example LANGUAGES CXX)

find_package(gapf 0.1 REQUIRED)

add_executable(downstream-example main.cpp)
target_link_libraries(downstream-example PRIVATE gapf::planning gapf::mapping gapf::detect)

# Every installed header in one translation unit: the install is complete (no header includes one
# that stayed in the source tree) and the exported targets carry every include path they need.
get_target_property(gapf_include_dirs gapf::world INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB_RECURSE gapf_headers LIST_DIRECTORIES false ${gapf_include_dirs}/gapf/*.hpp)
if(NOT gapf_headers)
  message(FATAL_ERROR "no gapf headers under ${gapf_include_dirs}")
endif()
list(TRANSFORM gapf_headers PREPEND "#include \"")
list(TRANSFORM gapf_headers APPEND "\"")
list(JOIN gapf_headers "\n" gapf_includes)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp CONTENT "${gapf_includes}\n")
add_library(all-headers OBJECT ${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp)
target_link_libraries(all-headers PRIVATE gapf::planning gapf::mapping gapf::detect)
