# tests for pipeline: exports (QGC .plan/WPL, GeoJSON/KML through GDAL's ogrinfo, CSV), thinning,
# plots, the overlay video and the HTML viewer (screenshotted by headless Chromium).
# ogrinfo (Debian gdal-bin) and chromium (Debian chromium) must be installed: those tests fail,
# with a message naming the package, when they are not.
# gapf_scene: the renderer's seeded telemetry noise (gauss_markov.hpp) for the uncertainty tests.
gapf_module_tests(pipeline gapf::pipeline gapf_scene ${GeographicLib_LIBRARIES} ${OpenCV_LIBS})
# The photo-folder and DJI-card tests write DJI-style JPEGs with exiv2 itself (tests/support/dji_photo_writer.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GAPF_TEST_EXIV2 REQUIRED exiv2>=0.27)
foreach(t pipeline_test_photo_folder pipeline_test_dji_card)
  target_include_directories(${t} SYSTEM PRIVATE ${GAPF_TEST_EXIV2_INCLUDE_DIRS})
  target_link_libraries(${t} PRIVATE ${GAPF_TEST_EXIV2_LINK_LIBRARIES})
endforeach()
# The generated options (pipeline/src/cli_params.hpp) are tested in-process too.
target_include_directories(pipeline_test_run_params PRIVATE ${PROJECT_SOURCE_DIR}/pipeline/src)
# The read-ahead's frame source (pipeline/src/frame_source.hpp) is tested directly.
target_include_directories(pipeline_test_read_ahead PRIVATE ${PROJECT_SOURCE_DIR}/pipeline/src)
