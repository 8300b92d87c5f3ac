# The gapf executable: one subcommand per file (cmd_*.cpp), registered in main.cpp.
# viewer/: the HTML viewer's page and three.js, compiled into gapf::viewer_assets.
add_subdirectory(viewer)
file(GLOB GAPF_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(gapf_pipeline ${GAPF_PIPELINE_SOURCES})
add_library(gapf::pipeline ALIAS gapf_pipeline)
target_include_directories(gapf_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The version, from the top-level project(... VERSION ...): gapf/pipeline/version.hpp.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/gapf/pipeline/version.hpp @ONLY)
target_include_directories(gapf_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
target_link_libraries(gapf_pipeline PUBLIC gapf::planning gapf::detect gapf::mapping CLI11::CLI11 PRIVATE gapf::viewer_assets ${OpenCV_LIBS} gapf::warnings)

add_executable(gapf main.cpp)
target_link_libraries(gapf PRIVATE gapf::pipeline gapf::warnings)

# Installed as <prefix>/bin/gapf (cmake/GapfInstall.cmake installs the model beside it, in
# <prefix>/share/gapf); resources.cpp falls back to the configured data folder.
install(TARGETS gapf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
set_property(SOURCE src/resources.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             GAPF_INSTALL_FULL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}"
             GAPF_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
