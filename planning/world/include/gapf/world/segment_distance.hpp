#pragma once
// The smallest surface distance from a segment to one primitive obstacle: what
// PrimitiveWorld::segmentClearance needs per segment, instead of sampling the segment.
//
// The signed distance to a convex solid is convex along a line, so its minimum over a segment is
// found exactly: in closed form for a sphere, for a column where the nearest point is on its side
// (the segment's closest approach to the axis, within the column's height), and for a box (the
// squared distance is a piecewise quadratic in the segment parameter, with at most six pieces);
// otherwise (a column's rims and caps, a segment that enters the solid) by a golden-section
// search whose bracket bounds the error (1-Lipschitz: min >= f(best) - bracket length), stopped
// below kSegmentDistanceTolerance.
#include "gapf/common/obstacle.hpp"

namespace gapf::world {

// [m] The numeric cases' accuracy: the result is never below the true minimum and at most this
// above it (the closed forms: to rounding).
inline constexpr double kSegmentDistanceTolerance = 1e-9;

// min over t in [0, 1] of surfaceDistance(o, a + t (b - a)).distance (negative if the segment
// enters the obstacle). a == b gives the point's distance.
double segmentSurfaceDistance(const Obstacle& o, const Vec3& a_W, const Vec3& b_W);

// segmentSurfaceDistance(o, a, b) <= radius, decided with less work where the search can stop
// early (a value at or below radius, or a certified bound above it).
bool segmentWithin(const Obstacle& o, const Vec3& a_W, const Vec3& b_W, double radius);

}  // namespace gapf::world
