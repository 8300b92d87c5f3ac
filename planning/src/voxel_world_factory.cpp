#include "gapf/common/input_error.hpp"
#include "gapf/planning/scenario.hpp"
#include "gapf/world/voxel_world.hpp"

#include <stdexcept>

namespace gapf::planning {

// A scenario's map: a Moving AI .3dmap (voxel size = map.resolution) or an OctoMap .bt (its own
// resolution). The scenario's bounds are ignored for maps: the map's extent is the world.
std::unique_ptr<World> makeVoxelWorld(const Scenario& scenario) {
  const MapSource& map = *scenario.map;
  world::VoxelWorldConfig cfg;
  cfg.resolution = map.resolution;
  cfg.threat = scenario.threat;
  cfg.default_class = map.cls;
  cfg.default_confidence = map.confidence;
  const std::string ext = map.file.extension().string();
  if (ext == ".3dmap") return std::make_unique<world::VoxelWorld>(world::VoxelWorld::fromMovingAi(map.file, cfg));
  if (ext == ".bt") return std::make_unique<world::VoxelWorld>(world::VoxelWorld::fromBt(map.file, cfg));
  throw InputError("scenario '" + scenario.name + "': expected a Moving AI .3dmap or an OctoMap .bt file",
                   {map.file.string(), 0, "map.file"});
}

}  // namespace gapf::planning
