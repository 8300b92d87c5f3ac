#pragma once
// An independent brute-force collision checker for tests: its own distance formulas, no spatial
// index, dense sampling. Planners are never checked by the world they planned in.
#include "gapf/common/obstacle.hpp"
#include "gapf/planning/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace gapf::testing {

// Distance from p to the solid obstacle (0 inside), written from the shape definitions.
inline double bruteDistance(const gapf::Obstacle& o, const Vec3& p) {
  using gapf::Shape;
  switch (o.shape) {
    case Shape::Sphere: return std::max(0.0, (p - o.p_W).norm() - o.radius);
    case Shape::Column: {
      const double radial = std::hypot(p.x() - o.p_W.x(), p.y() - o.p_W.y());
      const double dr = std::max(0.0, radial - o.radius);
      const double dz = std::max({0.0, o.p_W.z() - p.z(), p.z() - (o.p_W.z() + o.height)});
      return std::hypot(dr, dz);
    }
    case Shape::Box: {
      double s = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double d = std::max(0.0, std::abs(p[i] - o.p_W[i]) - o.half_extents[i]);
        s += d * d;
      }
      return std::sqrt(s);
    }
  }
  return 0.0;
}

inline double bruteClearance(const std::vector<gapf::Obstacle>& obstacles, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : obstacles) best = std::min(best, bruteDistance(o, p));
  return best;
}

struct PathCheck {
  bool ok = true;
  double min_clearance = std::numeric_limits<double>::infinity();
  bool in_bounds = true;
};

// Samples every segment at <= `spacing` metres.
inline PathCheck checkPath(const std::vector<gapf::Obstacle>& obstacles, const gapf::Aabb& bounds,
                           const std::vector<planning::Waypoint>& path, double safety_radius, double spacing = 0.01) {
  PathCheck c;
  auto visit = [&](const Vec3& p) {
    const double d = bruteClearance(obstacles, p);
    c.min_clearance = std::min(c.min_clearance, d);
    if (!bounds.contains(p)) c.in_bounds = false;
  };
  if (path.empty()) return c;
  visit(path.front().p_W);
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec3 a = path[i - 1].p_W, b = path[i].p_W;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 1; k <= n; ++k) visit(a + (b - a) * (double(k) / n));
  }
  // A tolerance of 1e-6 m for floating point at the sampling points.
  c.ok = c.in_bounds && c.min_clearance >= safety_radius - 1e-6;
  return c;
}

inline double sumOfTurningAngles(const std::vector<planning::Waypoint>& path) {
  double sum = 0.0;
  for (size_t i = 2; i < path.size(); ++i) {
    const Vec3 a = path[i - 1].p_W - path[i - 2].p_W;
    const Vec3 b = path[i].p_W - path[i - 1].p_W;
    if (a.norm() < 1e-12 || b.norm() < 1e-12) continue;
    sum += std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
  }
  return sum;
}

}  // namespace gapf::testing
