// Waypoint thinning: Ramer-Douglas-Peucker in 3D whose removals are re-checked against the
// obstacles (pipeline/src/export_thin.cpp).
#include "gapf/common/input_error.hpp"
#include "export_test_util.hpp"

#include "gapf/world/primitive_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gapf::pipeline {
namespace {

double pointSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

std::vector<Vec3> pointsOf(const PathDocument& doc) {
  std::vector<Vec3> out;
  for (const auto& w : doc.waypoints) out.push_back(w.p_W);
  return out;
}

world::PrimitiveWorld worldOf(const PathDocument& doc) {
  std::vector<gapf::Obstacle> list;
  for (const auto& o : doc.obstacles) list.push_back(o.obstacle);
  return world::PrimitiveWorld({Vec3::Constant(-100), Vec3::Constant(100)}, list);
}

PathObstacle column(const Vec3& base, double r, double h) {
  PathObstacle o;
  o.obstacle.shape = gapf::Shape::Column;
  o.obstacle.cls = ObstacleClass::Pole;
  o.obstacle.p_W = base;
  o.obstacle.radius = r;
  o.obstacle.height = h;
  o.threat_distance = 1.0;
  return o;
}

TEST(Thinning, DenseStraightLineKeepsOnlyItsEnds) {
  std::vector<Vec3> line;
  for (int i = 0; i <= 200; ++i) line.push_back(Vec3(0.2 * i, 0.1 * i, 0.05 * i));
  const ThinningResult r = thinWaypoints(line, {}, 0.3, {});
  EXPECT_EQ(r.kept, (std::vector<std::size_t>{0, 200}));
}

TEST(Thinning, KeepsCornersLargerThanTheToleranceOnly) {
  std::vector<Vec3> zig;
  for (int i = 0; i <= 10; ++i) zig.push_back(Vec3(i, (i % 2) ? 1.0 : 0.0, 2.0));
  ThinningConfig cfg;
  cfg.tolerance = 0.5;
  EXPECT_EQ(thinWaypoints(zig, {}, 0.3, cfg).kept.size(), zig.size());  // 1 m teeth stay
  cfg.tolerance = 1.5;
  EXPECT_EQ(thinWaypoints(zig, {}, 0.3, cfg).kept.size(), 2u);  // flattened
}

TEST(Thinning, RefusesAShortcutThroughAnObstacle) {
  // The detour bends 0.4 m around a pole: within the 0.5 m tolerance, so shape-only RDP drops the
  // middle waypoint, and the straight replacement would pass through the pole.
  const std::vector<Vec3> path{{0, 0, 5}, {5, 0.4, 5}, {10, 0, 5}};
  const std::vector<PathObstacle> pole{column({5, 0, 0}, 0.2, 10)};
  ThinningConfig cfg;
  cfg.tolerance = 0.5;
  EXPECT_EQ(thinWaypoints(path, {}, 0.1, cfg).kept, (std::vector<std::size_t>{0, 2}));
  const ThinningResult checked = thinWaypoints(path, pole, 0.1, cfg);
  EXPECT_EQ(checked.kept, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(checked.rejected_shortcuts, 1u);
}

TEST(Thinning, PlannedPathKeepsShapeAndClearance) {
  const PathDocument doc = test::complexRaw();
  const std::vector<Vec3> points = pointsOf(doc);
  ASSERT_GT(points.size(), 300u);
  ThinningConfig cfg;
  cfg.tolerance = 0.5;
  const ThinningResult r = thinWaypoints(points, doc.obstacles, doc.safety_radius, cfg);
  ASSERT_GE(r.kept.size(), 2u);
  EXPECT_EQ(r.kept.front(), 0u);
  EXPECT_EQ(r.kept.back(), points.size() - 1);
  EXPECT_TRUE(std::is_sorted(r.kept.begin(), r.kept.end()));
  EXPECT_LT(r.kept.size(), points.size() / 10) << "a dense 0.2 m path should thin a lot";

  const world::PrimitiveWorld world = worldOf(doc);
  for (size_t s = 1; s < r.kept.size(); ++s) {
    const Vec3& a = points[r.kept[s - 1]];
    const Vec3& b = points[r.kept[s]];
    EXPECT_TRUE(world.isSegmentFree(a, b, doc.safety_radius)) << "segment " << s;
    // Shape: every waypoint the segment replaces lies within the tolerance of it.
    double c_min = std::numeric_limits<double>::infinity();
    for (size_t m = r.kept[s - 1]; m <= r.kept[s]; ++m) {
      EXPECT_LE(pointSegment(points[m], a, b), cfg.tolerance + 1e-9) << "waypoint " << m;
      c_min = std::min(c_min, world.clearance(points[m]));
    }
    // Clearance: within the tolerance of the replaced waypoints' (sampled along the segment).
    for (int k = 0; k <= 50; ++k) {
      const double c = world.clearance(a + (b - a) * (k / 50.0));
      EXPECT_GE(c, std::min(c_min, std::max(doc.safety_radius, c_min - cfg.tolerance)) - 1e-6) << "segment " << s;
    }
  }
}

TEST(Thinning, ObstacleCheckMattersOnThePlannedPath) {
  // At a generous tolerance shape-only RDP cuts into the U-trap; the checked version does not.
  const PathDocument doc = test::complexRaw();
  const std::vector<Vec3> points = pointsOf(doc);
  const world::PrimitiveWorld world = worldOf(doc);
  ThinningConfig cfg;
  cfg.tolerance = 3.0;
  auto collisions = [&](const ThinningResult& r) {
    int n = 0;
    for (size_t s = 1; s < r.kept.size(); ++s)
      n += world.isSegmentFree(points[r.kept[s - 1]], points[r.kept[s]], doc.safety_radius) ? 0 : 1;
    return n;
  };
  const ThinningResult blind = thinWaypoints(points, {}, doc.safety_radius, cfg);
  const ThinningResult checked = thinWaypoints(points, doc.obstacles, doc.safety_radius, cfg);
  EXPECT_GT(collisions(blind), 0);
  EXPECT_EQ(collisions(checked), 0);
  EXPECT_GT(checked.rejected_shortcuts, 0u);
}

TEST(Thinning, ZeroToleranceKeepsEveryBend) {
  const std::vector<Vec3> path{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {2, 2, 1}};
  ThinningConfig cfg;
  cfg.tolerance = 0.0;
  EXPECT_EQ(thinWaypoints(path, {}, 0.3, cfg).kept, (std::vector<std::size_t>{0, 2, 3, 4}));
}

TEST(Thinning, RejectsABadTolerance) {
  ThinningConfig cfg;
  cfg.tolerance = -1.0;
  EXPECT_THROW(thinWaypoints({{0, 0, 0}, {1, 1, 1}, {2, 2, 3}}, {}, 0.3, cfg), gapf::InputError);
  cfg.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(thinWaypoints({{0, 0, 0}, {1, 1, 1}, {2, 2, 3}}, {}, 0.3, cfg), gapf::InputError);
}

}  // namespace
}  // namespace gapf::pipeline
