# gapf::world: what mapping and planning both stand on (planning/world/README.md). The common
# types (frames, obstacles and their classes, Eq. 7, the camera, InputError, logging, atomic
# output; headers gapf/common/), the query interfaces CollisionWorld and ThreatField, and the two
# worlds behind them, PrimitiveWorld and VoxelWorld with its OctoMap .bt I/O (headers gapf/world/).
# OctoMap and DynamicEDT3D stay out of its headers (voxel_world_impl.hpp).
gapf_add_module(world)
target_include_directories(gapf_world SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${DYNAMICEDT3D_INCLUDE_DIRS})
target_link_libraries(gapf_world
  PUBLIC Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES} ${DYNAMICEDT3D_LIBRARIES})
