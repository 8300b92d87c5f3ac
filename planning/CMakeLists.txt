# gapf::common: logging facade, atomic output, obstacle classes and Eq. 7. It lives under
# planning/ because the top-level layout is fixed; every module links it.
gapf_add_module(common DIR common SOURCES
  common/src/log.cpp
  common/src/atomic_file.cpp
  common/src/obstacle_class.cpp
  common/src/camera.cpp
  common/src/input_error.cpp
  common/src/obstacle.cpp
  common/src/param_visitor.cpp)
# nlohmann_json: the declared settings' JSON reader and writer (gapf/common/param_visitor.hpp).
target_link_libraries(gapf_common PUBLIC Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json)

# gapf::planning: worlds, planners, scenario/path JSON adapter.
# nanoflann (libnanoflann-dev, header-only): the k-d tree behind the RRT planners' nearest-node
# queries (src/nearest_index.hpp).
find_package(nanoflann REQUIRED)
gapf_add_module(planning)
target_include_directories(gapf_planning SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${DYNAMICEDT3D_INCLUDE_DIRS})
target_link_libraries(gapf_planning
  PUBLIC gapf::common nlohmann_json::nlohmann_json nanoflann::nanoflann ${OCTOMAP_LIBRARIES} ${DYNAMICEDT3D_LIBRARIES})
