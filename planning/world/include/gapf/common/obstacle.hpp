#pragma once
// Primitive obstacles. Their distance is always to the SURFACE (the paper's d(X, X_t) measured to
// the obstacle's extent, not its centre; SPEC "Potential fields"). In the world module because
// mapping builds them and planning plans around them.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle_class.hpp"

#include <string>

namespace gapf {

enum class Shape {
  Sphere,  // centre p_W, radius                       (non-rigid: tree canopy)
  Column,  // vertical cylinder, base centre p_W (z = base), radius, height  (pole, sign, building)
  Box      // axis-aligned box, centre p_W, half_extents (building footprints)
};

std::string_view toString(Shape s);

struct Aabb {
  Vec3 min = Vec3::Constant(0.0);
  Vec3 max = Vec3::Constant(0.0);
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  Aabb inflated(double r) const { return {min.array() - r, max.array() + r}; }
  Vec3 centre() const { return 0.5 * (min + max); }
};

struct Obstacle {
  std::string id;  // user-facing label, e.g. "C4"
  Shape shape = Shape::Sphere;
  ObstacleClass cls = ObstacleClass::Tree;
  double confidence = 1.0;  // tau_i in Eq. 7
  Vec3 p_W = Vec3::Zero();  // sphere/box: centre; column: centre of its base
  double radius = 0.0;      // sphere, column
  double height = 0.0;      // column
  Vec3 half_extents = Vec3::Zero();  // box

  Aabb bounds() const;
};

// Signed distance from p_W to the obstacle surface (negative inside) and the outward unit
// direction at the closest surface point (from the obstacle towards p_W). Inside, the direction
// points along the shortest way out.
struct SurfaceDistance {
  double distance = 0.0;
  Vec3 direction = Vec3::UnitZ();
};
SurfaceDistance surfaceDistance(const Obstacle& o, const Vec3& p_W);

// Throws std::invalid_argument naming the field if the obstacle is malformed (non-positive
// radius, NaN, confidence outside (0, 1], ...).
void validate(const Obstacle& o);

}  // namespace gapf
