// Waypoint thinning for mission tools: Ramer-Douglas-Peucker in 3D (the polyline keeps its shape
// within `tolerance`), where every removal is also re-checked against the obstacles of the path
// document with world::PrimitiveWorld, so that thinning never cuts a corner into an obstacle.
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/world/primitive_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

namespace gapf::pipeline {
namespace {

double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

ThinningResult thinWaypoints(const std::vector<Vec3>& points_W, const std::vector<PathObstacle>& obstacles,
                             double safety_radius, const ThinningConfig& config) {
  if (!(config.tolerance >= 0.0) || !std::isfinite(config.tolerance))
    throw InputError("thinning tolerance must be a finite number >= 0");
  ThinningResult result;
  const size_t n = points_W.size();
  if (n <= 2) {
    for (size_t i = 0; i < n; ++i) result.kept.push_back(i);
    return result;
  }

  // The obstacles as a planning world; its bounds only need to hold every shortcut, and every
  // shortcut lies inside the bounding box of the waypoints.
  std::unique_ptr<world::PrimitiveWorld> world;
  std::vector<double> clearance(n, std::numeric_limits<double>::infinity());
  if (!obstacles.empty()) {
    gapf::Aabb bounds{points_W[0], points_W[0]};
    for (const Vec3& p : points_W) {
      bounds.min = bounds.min.cwiseMin(p);
      bounds.max = bounds.max.cwiseMax(p);
    }
    std::vector<gapf::Obstacle> list;
    list.reserve(obstacles.size());
    for (const PathObstacle& o : obstacles) list.push_back(o.obstacle);
    world = std::make_unique<world::PrimitiveWorld>(bounds.inflated(safety_radius + 1.0), std::move(list));
    if (config.keep_clearance)
      for (size_t i = 0; i < n; ++i) clearance[i] = world->clearance(points_W[i]);
  }

  auto shortcutAllowed = [&](size_t i, size_t j) {
    if (!world) return true;
    double radius = safety_radius;
    if (config.keep_clearance) {
      const double c = *std::min_element(clearance.begin() + static_cast<std::ptrdiff_t>(i),
                                         clearance.begin() + static_cast<std::ptrdiff_t>(j) + 1);
      if (std::isfinite(c)) radius = std::max(radius, c - config.tolerance);
    }
    return world->isSegmentFree(points_W[i], points_W[j], radius);
  };

  std::vector<char> keep(n, 0);
  keep.front() = keep.back() = 1;
  // Explicit stack: a path of thousands of 0.2 m steps must not recurse thousands deep.
  std::vector<std::pair<size_t, size_t>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (j <= i + 1) continue;
    size_t k = i + 1;
    double dmax = -1.0;
    for (size_t m = i + 1; m < j; ++m) {
      const double d = pointSegmentDistance(points_W[m], points_W[i], points_W[j]);
      if (d > dmax) {
        dmax = d;
        k = m;
      }
    }
    if (dmax <= config.tolerance) {
      if (shortcutAllowed(i, j)) continue;  // every waypoint strictly between i and j goes
      ++result.rejected_shortcuts;
    }
    keep[k] = 1;
    stack.emplace_back(k, j);
    stack.emplace_back(i, k);
  }
  for (size_t i = 0; i < n; ++i)
    if (keep[i]) result.kept.push_back(i);
  return result;
}

}  // namespace gapf::pipeline
