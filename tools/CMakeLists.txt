# Each tools/<name>/ folder with a CMakeLists.txt is one tool (or a support library for tools and
# tests, such as tools/scene).
file(GLOB GAPF_TOOL_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
# downstream-example is a separate project built against the installed gapf (setup/check-install.sh).
list(REMOVE_ITEM GAPF_TOOL_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/downstream-example)
foreach(dir ${GAPF_TOOL_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
