#pragma once
// A hollow cube of six boxes around (10, 10, 10): no way in, so only the stop condition (or a
// planner's own failure) ends a search for a goal inside it. Shared by the contract and the
// stop/scale tests.
#include "gapf/common/obstacle.hpp"

#include <vector>

namespace gapf::testing {

inline std::vector<gapf::Obstacle> sealedBox() {
  using gapf::Obstacle;
  std::vector<Obstacle> walls;
  const double inner = 1.5, t = 0.4, outer = inner + t;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      Obstacle o{.id = "w", .shape = gapf::Shape::Box, .cls = ObstacleClass::Building, .confidence = 1.0};
      o.p_W = Vec3::Constant(10.0);
      o.p_W[axis] += side * (inner + t / 2);
      o.half_extents = Vec3::Constant(outer);
      o.half_extents[axis] = t / 2;
      walls.push_back(o);
    }
  return walls;
}

}  // namespace gapf::testing
