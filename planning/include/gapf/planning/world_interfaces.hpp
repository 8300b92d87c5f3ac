#pragma once
// Planners see the world through its query interfaces alone (gapf/world/world.hpp), never a
// concrete world: these names, and only these, are planning's.
#include "gapf/world/world.hpp"

namespace gapf::planning {

using world::CollisionWorld;
using world::NearObstacle;
using world::ThreatField;
using world::World;

}  // namespace gapf::planning
