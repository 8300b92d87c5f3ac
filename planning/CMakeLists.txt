# gapf::world (planning/world/): the common types, the world interfaces and the primitive and
# voxel worlds. It lives in a folder of its own under planning/ because the top-level layout is
# fixed; mapping and planning both link it, and neither links the other.
add_subdirectory(world)

# gapf::planning: planners, path processing, scenario/path JSON adapter.
# nanoflann (libnanoflann-dev, header-only): the k-d tree behind the RRT planners' nearest-node
# queries (src/nearest_index.hpp).
find_package(nanoflann REQUIRED)
gapf_add_module(planning)
target_link_libraries(gapf_planning
  PUBLIC gapf::world nlohmann_json::nlohmann_json nanoflann::nanoflann)
