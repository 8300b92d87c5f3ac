#pragma once
// Primitive obstacles for the tests, one builder per shape (ids optional).
#include "gapf/common/obstacle.hpp"

#include <string>

namespace gapf::testing {

inline gapf::Obstacle obstacleOf(gapf::Shape shape, ObstacleClass cls, const Vec3& p_W, double conf, std::string id) {
  gapf::Obstacle o;
  o.id = std::move(id);
  o.shape = shape;
  o.cls = cls;
  o.p_W = p_W;
  o.confidence = conf;
  return o;
}
inline gapf::Obstacle sphereAt(ObstacleClass cls, const Vec3& centre, double r, double conf = 0.9, std::string id = {}) {
  gapf::Obstacle o = obstacleOf(gapf::Shape::Sphere, cls, centre, conf, std::move(id));
  o.radius = r;
  return o;
}
inline gapf::Obstacle columnAt(ObstacleClass cls, const Vec3& base, double r, double h, double conf = 0.9,
                                   std::string id = {}) {
  gapf::Obstacle o = obstacleOf(gapf::Shape::Column, cls, base, conf, std::move(id));
  o.radius = r;
  o.height = h;
  return o;
}
inline gapf::Obstacle boxAt(ObstacleClass cls, const Vec3& centre, const Vec3& half, double conf = 0.9,
                                std::string id = {}) {
  gapf::Obstacle o = obstacleOf(gapf::Shape::Box, cls, centre, conf, std::move(id));
  o.half_extents = half;
  return o;
}

}  // namespace gapf::testing
