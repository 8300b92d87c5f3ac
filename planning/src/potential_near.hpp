#pragma once
// Eq. 5-12 over a near set the caller already has (the IAPF walker reuses one query's superset
// for several steps); totalForce is this after its own nearObstacles query.
#include "gapf/planning/potential.hpp"

#include <vector>

namespace gapf::planning::detail {

// `near` must list, sorted by index, every obstacle within its own threat distance + safety_radius
// of p, with exact distances (World::nearObstacles at maxThreatDistance() + safety_radius lists
// a superset); the others add nothing to the sums.
ForceField forceFromNear(const Vec3& p, const Vec3& goal, double safety_radius, const PotentialConfig& cfg,
                         const std::vector<NearObstacle>& near);

}  // namespace gapf::planning::detail
