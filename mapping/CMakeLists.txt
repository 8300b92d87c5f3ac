# gapf::mapping: camera files, telemetry (pose files, DJI SRT, fixed pose), geodetic <-> ENU,
# lifting 2D detections to 3D obstacles, fusion across frames, OctoMap export. See README.md.
# cv::undistortPoints lives in calib3d, which the top level does not ask for (directory scope).
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)

gapf_add_module(mapping)
target_include_directories(gapf_mapping SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(gapf_mapping
  PUBLIC gapf::planning nlohmann_json::nlohmann_json
  PRIVATE ${OpenCV_LIBS} ${GeographicLib_LIBRARIES})
