#include "gapf/common/obstacle.hpp"

#include <cmath>
#include <stdexcept>

namespace gapf {

std::string_view toString(Shape s) {
  switch (s) {
    case Shape::Sphere: return "sphere";
    case Shape::Column: return "column";
    case Shape::Box: return "box";
  }
  return "unknown";
}

Aabb Obstacle::bounds() const {
  switch (shape) {
    case Shape::Sphere: return {p_W.array() - radius, p_W.array() + radius};
    case Shape::Column:
      return {Vec3(p_W.x() - radius, p_W.y() - radius, p_W.z()),
              Vec3(p_W.x() + radius, p_W.y() + radius, p_W.z() + height)};
    case Shape::Box: return {p_W - half_extents, p_W + half_extents};
  }
  return {};
}

namespace {

// Outside a convex solid: distance and direction from its closest point.
SurfaceDistance fromClosestPoint(const Vec3& p, const Vec3& closest) {
  const Vec3 d = p - closest;
  const double n = d.norm();
  return {n, n > 0.0 ? Vec3(d / n) : Vec3::UnitZ()};
}

SurfaceDistance sphereDistance(const Obstacle& o, const Vec3& p) {
  const Vec3 d = p - o.p_W;
  const double n = d.norm();
  return {n - o.radius, n > 0.0 ? Vec3(d / n) : Vec3::UnitZ()};
}

SurfaceDistance columnDistance(const Obstacle& o, const Vec3& p) {
  const Eigen::Vector2d radial(p.x() - o.p_W.x(), p.y() - o.p_W.y());
  const double rn = radial.norm();
  const Eigen::Vector2d radial_dir = rn > 0.0 ? Eigen::Vector2d(radial / rn) : Eigen::Vector2d(1, 0);
  const double z0 = o.p_W.z();
  const double z1 = z0 + o.height;
  const bool inside_radially = rn <= o.radius;
  const bool inside_vertically = p.z() >= z0 && p.z() <= z1;
  if (inside_radially && inside_vertically) {
    // Inside: leave through the nearest face.
    const double to_side = o.radius - rn;
    const double to_top = z1 - p.z();
    const double to_bottom = p.z() - z0;
    if (to_side <= to_top && to_side <= to_bottom) return {-to_side, Vec3(radial_dir.x(), radial_dir.y(), 0.0)};
    if (to_top <= to_bottom) return {-to_top, Vec3::UnitZ()};
    return {-to_bottom, -Vec3::UnitZ()};
  }
  const double cr = std::min(rn, o.radius);
  const Vec3 closest(o.p_W.x() + radial_dir.x() * cr, o.p_W.y() + radial_dir.y() * cr,
                     std::clamp(p.z(), z0, z1));
  return fromClosestPoint(p, closest);
}

SurfaceDistance boxDistance(const Obstacle& o, const Vec3& p) {
  const Vec3 local = p - o.p_W;
  const Vec3 q = local.cwiseAbs() - o.half_extents;
  if ((q.array() <= 0.0).all()) {
    int axis = 0;
    q.maxCoeff(&axis);  // the face nearest to p (largest, i.e. least negative, q)
    Vec3 dir = Vec3::Zero();
    dir[axis] = local[axis] >= 0.0 ? 1.0 : -1.0;
    return {q[axis], dir};
  }
  const Vec3 closest = o.p_W + local.cwiseMax(-o.half_extents).cwiseMin(o.half_extents);
  return fromClosestPoint(p, closest);
}

}  // namespace

SurfaceDistance surfaceDistance(const Obstacle& o, const Vec3& p_W) {
  switch (o.shape) {
    case Shape::Sphere: return sphereDistance(o, p_W);
    case Shape::Column: return columnDistance(o, p_W);
    case Shape::Box: return boxDistance(o, p_W);
  }
  return {};
}

void validate(const Obstacle& o) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw std::invalid_argument("obstacle '" + o.id + "': " + field + " " + why);
  };
  if (!o.p_W.allFinite()) fail("position", "must be finite");
  if (!(o.confidence > 0.0 && o.confidence <= 1.0)) fail("confidence", "must be in (0, 1]");
  switch (o.shape) {
    case Shape::Sphere:
      if (!(o.radius > 0.0) || !std::isfinite(o.radius)) fail("r", "must be a positive number");
      break;
    case Shape::Column:
      if (!(o.radius > 0.0) || !std::isfinite(o.radius)) fail("r", "must be a positive number");
      if (!(o.height > 0.0) || !std::isfinite(o.height)) fail("h", "must be a positive number");
      break;
    case Shape::Box:
      if (!(o.half_extents.array() > 0.0).all() || !o.half_extents.allFinite())
        fail("size", "must be three positive numbers");
      break;
  }
}

}  // namespace gapf
