# gapf::mapping: camera files, telemetry (pose files, DJI SRT, photo metadata, fixed pose), geodetic <-> ENU,
# lifting 2D detections to 3D obstacles, fusion across frames, OctoMap export. See README.md.
# cv::undistortPoints lives in calib3d, which the top level does not ask for (directory scope);
# cv::convexHull (fusion's building outline in a view) in imgproc.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
# exiv2 reads the photos' EXIF, XMP and maker notes (photo_metadata.cpp); Debian ships a .pc file only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED exiv2>=0.27)
# GDAL reads digital elevation models (terrain.cpp, --dem); Debian libgdal-dev ships GDALConfig.cmake.
find_package(GDAL CONFIG REQUIRED)

gapf_add_module(mapping)
target_include_directories(gapf_mapping SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${EXIV2_INCLUDE_DIRS})
target_link_libraries(gapf_mapping
  PUBLIC gapf::world nlohmann_json::nlohmann_json
  PRIVATE ${OpenCV_LIBS} ${GeographicLib_LIBRARIES} ${EXIV2_LINK_LIBRARIES} GDAL::GDAL)
