# gapf::common: logging facade, atomic output, obstacle classes and Eq. 7. It lives under
# planning/ because the top-level layout is fixed; every module links it.
add_library(gapf_common
  common/src/log.cpp
  common/src/atomic_file.cpp
  common/src/obstacle_class.cpp
  common/src/camera.cpp
  common/src/input_error.cpp
  common/src/obstacle.cpp)
add_library(gapf::common ALIAS gapf_common)
target_include_directories(gapf_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common/include)
target_link_libraries(gapf_common PUBLIC Eigen3::Eigen spdlog::spdlog PRIVATE gapf::warnings)

# gapf::planning: worlds, planners, scenario/path JSON adapter.
# nanoflann (libnanoflann-dev, header-only): the k-d tree behind the RRT planners' nearest-node
# queries (src/nearest_index.hpp).
find_package(nanoflann REQUIRED)
file(GLOB GAPF_PLANNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(gapf_planning ${GAPF_PLANNING_SOURCES})
add_library(gapf::planning ALIAS gapf_planning)
target_include_directories(gapf_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(gapf_planning SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${DYNAMICEDT3D_INCLUDE_DIRS})
target_link_libraries(gapf_planning
  PUBLIC gapf::common nlohmann_json::nlohmann_json nanoflann::nanoflann ${OCTOMAP_LIBRARIES} ${DYNAMICEDT3D_LIBRARIES}
  PRIVATE gapf::warnings)
