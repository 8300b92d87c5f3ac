#include "gapf/planning/scenario.hpp"

#include "gapf/world/primitive_world.hpp"

#include <stdexcept>

namespace gapf::planning {

std::unique_ptr<World> makeVoxelWorld(const Scenario& scenario);  // voxel_world_factory.cpp

std::unique_ptr<World> makeWorld(const Scenario& scenario) {
  if (scenario.map) return makeVoxelWorld(scenario);
  return std::make_unique<world::PrimitiveWorld>(scenario.bounds, scenario.obstacles, scenario.threat);
}

}  // namespace gapf::planning
