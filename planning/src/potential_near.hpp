#pragma once
// Eq. 5-12 over a near set the caller already has (the IAPF walker reuses one query's superset
// for several steps); totalForce is this after its own nearObstacles query.
#include "gapf/planning/potential.hpp"

#include <vector>

namespace gapf::planning::detail {

// `near` must list exactly the obstacles within maxThreatDistance() + safety_radius of p, sorted
// by index, as World::nearObstacles returns them.
ForceField forceFromNear(const Vec3& p, const Vec3& goal, double safety_radius, const PotentialConfig& cfg,
                         const std::vector<NearObstacle>& near);

}  // namespace gapf::planning::detail
