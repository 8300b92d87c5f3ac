# tests for pipeline: exports (QGC .plan/WPL, GeoJSON/KML through GDAL's ogrinfo, CSV), thinning,
# plots, the overlay video and the HTML viewer (screenshotted by headless Chromium).
# ogrinfo (Debian gdal-bin) and chromium (Debian chromium) must be installed: those tests fail,
# with a message naming the package, when they are not.
# gapf_scene: the renderer's seeded telemetry noise (gauss_markov.hpp) for the uncertainty tests.
gapf_module_tests(pipeline gapf::pipeline gapf_scene ${GeographicLib_LIBRARIES} ${OpenCV_LIBS})
