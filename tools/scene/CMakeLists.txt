# tools/scene: the synthetic scene renderer (library gapf::scene + executable gapf-render).
# Used for detector training data, detector/mapping test input and the bundled sample sequence.
add_library(gapf_scene
  src/world.cpp
  src/world_json.cpp
  src/render.cpp
  src/formats.cpp
  src/dataset.cpp
  src/real_scale.cpp
  src/scatter_world.cpp)
add_library(gapf::scene ALIAS gapf_scene)
target_include_directories(gapf_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(gapf_scene SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(gapf_scene
  PUBLIC gapf::planning nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads
  PRIVATE ${GeographicLib_LIBRARIES} gapf::warnings)

add_executable(gapf-render src/main.cpp src/dji_survey.cpp)
target_link_libraries(gapf-render PRIVATE gapf::scene CLI11::CLI11 gapf::warnings)
# dji-survey writes the photos' EXIF, XMP and maker notes with exiv2 (as mapping reads them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GAPF_RENDER_EXIV2 REQUIRED exiv2>=0.27)
target_include_directories(gapf-render SYSTEM PRIVATE ${GAPF_RENDER_EXIV2_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(gapf-render PRIVATE ${GAPF_RENDER_EXIV2_LINK_LIBRARIES} ${GeographicLib_LIBRARIES})
# ... and the sloped variant's DEM as a GeoTIFF with GDAL.
find_package(GDAL CONFIG REQUIRED)
target_link_libraries(gapf-render PRIVATE GDAL::GDAL)

# Render-time benchmark (prints figures, asserts nothing).
add_executable(scene_bench src/bench.cpp)
target_link_libraries(scene_bench PRIVATE gapf::scene gapf::warnings)

# Tests live beside the tool (tests/CMakeLists.txt is processed after tools/, so its helpers are
# not available here; the top level has enabled testing): one executable, registered with CTest under the prefix "scene.".
if(GAPF_BUILD_TESTS)
  file(GLOB GAPF_SCENE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.cpp)
  add_executable(scene_tests ${GAPF_SCENE_TESTS})
  target_link_libraries(scene_tests PRIVATE gapf::scene ${GeographicLib_LIBRARIES} GTest::gtest GTest::gtest_main gapf::warnings)
  target_compile_definitions(scene_tests PRIVATE GAPF_SCENE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/test-tmp")
  gtest_discover_tests(scene_tests TEST_PREFIX "scene." DISCOVERY_TIMEOUT 60)
endif()
