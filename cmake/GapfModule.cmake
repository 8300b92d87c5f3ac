# gapf_add_module(<name> [DIR <subdir>] [SOURCES <file>...])
#
# One library per module, the same way for every module: the static library gapf_<name>, its alias
# gapf::<name> for in-tree users and the exported name gapf::<name> for find_package(gapf) users.
# Sources default to <subdir>/src/*.cpp (<subdir> defaults to the current folder); public headers
# are <subdir>/include, installed to ${CMAKE_INSTALL_INCLUDEDIR}. The project's warning flags are
# linked privately and only in the build tree, so the installed targets do not name gapf::warnings.
# The caller adds the module's own target_link_libraries().
function(gapf_add_module name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "DIR" "SOURCES")
  set(dir ${CMAKE_CURRENT_SOURCE_DIR})
  if(arg_DIR)
    set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${arg_DIR})
  endif()
  set(sources ${arg_SOURCES})
  if(NOT sources)
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/src/*.cpp)
  endif()
  set(target gapf_${name})
  add_library(${target} ${sources})
  add_library(gapf::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${dir}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # The project is built and its headers are only compiled as C++20: consumers get the same.
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:gapf::warnings>)
  install(TARGETS ${target} EXPORT gapfTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
endfunction()
