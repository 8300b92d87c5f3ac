# tests for mapping: each test_*.cpp is its own executable. gapf_scene: the scale test's world
# generator (scatter_world.hpp, shared with gapf-bench-map) and the rendered sample's truth reader.
gapf_module_tests(mapping gapf::mapping gapf_scene)
# The photo-metadata test writes DJI-style JPEGs with exiv2 itself (tests/support/dji_photo_writer.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GAPF_TEST_EXIV2 REQUIRED exiv2>=0.27)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_include_directories(mapping_test_photo_metadata SYSTEM PRIVATE ${GAPF_TEST_EXIV2_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mapping_test_photo_metadata PRIVATE ${GAPF_TEST_EXIV2_LINK_LIBRARIES} ${OpenCV_LIBS})
# The terrain test writes its DEMs as GeoTIFFs with GDAL.
find_package(GDAL CONFIG REQUIRED)
target_link_libraries(mapping_test_terrain PRIVATE GDAL::GDAL)
# The scale test reads map.bt back with OctoMap itself.
target_include_directories(mapping_test_obstacle_map_scale SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
