#pragma once
// pathClearance for a PrimitiveWorld (issue 12): the exact minimum over each segment
// (segment_distance.hpp) against the few obstacles near it, instead of sampling.
#include "gapf/planning/planner.hpp"
#include "gapf/planning/primitive_world.hpp"

#include <vector>

namespace gapf::planning::detail {

// min over the polyline of the surface distance to the nearest obstacle (+infinity without
// obstacles; a single point: its clearance), to within kSegmentDistanceTolerance.
double primitivePathClearance(const PrimitiveWorld& world, const std::vector<Waypoint>& path);

}  // namespace gapf::planning::detail
