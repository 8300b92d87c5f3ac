// The exact segment-to-obstacle distance (segment_distance.hpp) and the path clearance built on it
// (pathClearance on a PrimitiveWorld) against brute-force sampling.
#include "gapf/planning/planner.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/required_queries.hpp"
#include "gapf/world/segment_distance.hpp"
#include "independent_checker.hpp"
#include "obstacle_shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace gapf;
using namespace gapf::planning;
using namespace gapf::world;
using gapf::testing::boxAt;
using gapf::testing::columnAt;
using gapf::testing::sphereAt;

namespace {

// The minimum of surfaceDistance over a-b by sampling, and a bound on how far above the true
// minimum it can be. The distance is 1-Lipschitz and convex along the segment: a coarse pass
// finds the sample nearest the minimiser, which lies within one coarse step of it; a fine pass
// over those two steps then bounds the error by half a fine step.
struct Sampled {
  double min = std::numeric_limits<double>::infinity();
  double error = 0.0;
};
Sampled sampleSegment(const Obstacle& o, const Vec3& a, const Vec3& b) {
  auto f = [&](double t) { return surfaceDistance(o, a + t * (b - a)).distance; };
  constexpr int kCoarse = 2000, kFine = 2000;
  Sampled s;
  int best = 0;
  for (int k = 0; k <= kCoarse; ++k) {
    const double v = f(double(k) / kCoarse);
    if (v < s.min) {
      s.min = v;
      best = k;
    }
  }
  const double lo = std::max(0.0, double(best - 1) / kCoarse), hi = std::min(1.0, double(best + 1) / kCoarse);
  for (int k = 0; k <= kFine; ++k) s.min = std::min(s.min, f(lo + (hi - lo) * k / kFine));
  s.error = 0.5 * (hi - lo) / kFine * (b - a).norm();
  return s;
}

void expectMatchesSampling(const Obstacle& o, const Vec3& a, const Vec3& b, const std::string& what) {
  const double exact = segmentSurfaceDistance(o, a, b);
  const Sampled s = sampleSegment(o, a, b);
  // Never above a sample (it is the minimum), never below the true minimum.
  EXPECT_LE(exact, s.min + kSegmentDistanceTolerance) << what;
  EXPECT_GE(exact, s.min - s.error - kSegmentDistanceTolerance) << what;
}

Obstacle randomObstacle(std::mt19937_64& rng, int shape) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), size(0.2, 2.0), height(0.5, 6.0);
  const double x = pos(rng);
  const double y = pos(rng);
  const double z = pos(rng);
  const Vec3 p(x, y, z);
  if (shape == 0) return sphereAt(ObstacleClass::Tree, p, size(rng));
  if (shape == 1) {
    const double r = size(rng);
    return columnAt(ObstacleClass::Pole, p, r, height(rng));
  }
  const double hx = size(rng);
  const double hy = size(rng);
  const double hz = size(rng);
  return boxAt(ObstacleClass::Building, p, Vec3(hx, hy, hz));
}

}  // namespace

TEST(SegmentDistance, HandPickedCasesHaveTheirClosedFormValues) {
  const Obstacle column = columnAt(ObstacleClass::Building, Vec3(0, 0, 0), 1.0, 5.0);
  // Beside the side, tangent-like pass: closest approach to the axis 3 m.
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(-4, 3, 2), Vec3(4, 3, 2)), 2.0, 1e-12);
  // Level above the cap, passing over the rim's far side: 2 m up, radially 1.5 m past the rim.
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(2.5, -4, 7), Vec3(2.5, 4, 7)), std::hypot(1.5, 2.0), 1e-12);
  // Vertical beside the side, rising past the top: the side's distance.
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(3, 0, 3), Vec3(3, 0, 9)), 2.0, 1e-12);
  // Rising past the rim at 45 degrees (x + z = 8 in the plane y = 0): nearest the rim (1, 0, 5),
  // at (2, 0, 6), sqrt(2) away; found numerically.
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(4, 0, 4), Vec3(1, 0, 7)), std::sqrt(2.0), 1e-9);
  // Straight through: the deepest point, 1 m inside (axis at mid-height is 1 m from the side).
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(-3, 0, 2.5), Vec3(3, 0, 2.5)), -1.0, 1e-9);
  // A point.
  EXPECT_NEAR(segmentSurfaceDistance(column, Vec3(4, 0, 2), Vec3(4, 0, 2)), 3.0, 1e-12);

  const Obstacle sphere = sphereAt(ObstacleClass::Tree, Vec3(1, 1, 1), 0.5);
  EXPECT_NEAR(segmentSurfaceDistance(sphere, Vec3(-5, 1, 3), Vec3(5, 1, 3)), 1.5, 1e-12);
  EXPECT_NEAR(segmentSurfaceDistance(sphere, Vec3(3, 1, 1), Vec3(5, 1, 1)), 1.5, 1e-12);  // ends nearest

  const Obstacle box = boxAt(ObstacleClass::Building, Vec3(0, 0, 0), Vec3(1, 2, 3));
  EXPECT_NEAR(segmentSurfaceDistance(box, Vec3(-5, 4, 0), Vec3(5, 4, 0)), 2.0, 1e-12);         // past a face
  EXPECT_NEAR(segmentSurfaceDistance(box, Vec3(2, 3, -5), Vec3(2, 3, 5)), std::sqrt(2.0), 1e-12);  // past an edge
  EXPECT_NEAR(segmentSurfaceDistance(box, Vec3(3, 4, 6), Vec3(9, 9, 9)), std::sqrt(17.0), 1e-12);  // from a corner
  EXPECT_NEAR(segmentSurfaceDistance(box, Vec3(0, 0, -9), Vec3(0, 0, 9)), -1.0, 1e-9);          // through
}

TEST(SegmentDistance, EqualsBruteForceSamplingOnRandomSegments) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> end(-6.0, 6.0);
  for (int shape = 0; shape < 3; ++shape) {
    for (int n = 0; n < 400; ++n) {
      const Obstacle o = randomObstacle(rng, shape);
      const double ax = end(rng), ay = end(rng), az = end(rng);
      double bx = end(rng), by = end(rng), bz = end(rng);
      // Every fourth segment level, every eighth vertical: the closed forms' special cases.
      if (n % 4 == 1) bz = az;
      if (n % 8 == 3) bx = ax, by = ay;
      expectMatchesSampling(o, Vec3(ax, ay, az), Vec3(bx, by, bz),
                            std::string(toString(o.shape)) + " case " + std::to_string(n));
    }
  }
}

TEST(SegmentDistance, ColumnRimsAndCapsEqualBruteForceSampling) {
  // Segments crossing the height of the column's top or bottom near the rim: the numeric case.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Obstacle column = columnAt(ObstacleClass::Pole, Vec3(0.3, -0.2, 1.0), 0.8, 4.0);
  for (int n = 0; n < 300; ++n) {
    const double rim_z = n % 2 ? 5.0 : 1.0;
    const Vec3 a(2.0 * u(rng), 2.0 * u(rng), rim_z + 1.5 * u(rng));
    const Vec3 b(2.0 * u(rng), 2.0 * u(rng), rim_z + 1.5 * u(rng));
    expectMatchesSampling(column, a, b, "rim case " + std::to_string(n));
  }
}

namespace {
// A world that is not a PrimitiveWorld and answers only the required queries: pathClearance samples
// it (the general method).
using Forwarding = RequiredQueriesOf;
}  // namespace

TEST(PathClearance, ExactOnPrimitiveWorldsAgainstTheIndependentChecker) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 20.0), size(0.3, 1.5), height(2.0, 12.0);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < 40; ++i) {
    const double x = pos(rng), y = pos(rng), z = pos(rng) * 0.5;
    const double s = size(rng);
    if (i % 3 == 0) obstacles.push_back(sphereAt(ObstacleClass::Tree, Vec3(x, y, z), s));
    else if (i % 3 == 1) obstacles.push_back(columnAt(ObstacleClass::Pole, Vec3(x, y, 0), s, height(rng)));
    else obstacles.push_back(boxAt(ObstacleClass::Building, Vec3(x, y, z), Vec3(s, 0.5 * s, 2.0 * s)));
  }
  const PrimitiveWorld world({Vec3::Zero(), Vec3::Constant(20.0)}, obstacles);
  const Forwarding sampled(world);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Waypoint> path;
    for (int k = 0; k < 6; ++k) {
      const double x = pos(rng), y = pos(rng), z = pos(rng) * 0.5;
      path.push_back({Vec3(x, y, z), Stage::Rrt});
    }
    const double exact = pathClearance(world, path);
    // The checker's own distance formulas (0 inside), every 2 mm.
    constexpr double kSpacing = 0.002;
    const double brute = gapf::testing::checkPath(obstacles, world.bounds(), path, 0.0, kSpacing).min_clearance;
    EXPECT_LE(std::max(exact, 0.0), brute + kSegmentDistanceTolerance) << "trial " << trial;
    EXPECT_GE(std::max(exact, 0.0), brute - kSpacing / 2 - kSegmentDistanceTolerance) << "trial " << trial;
    // Never above the general method's samples (which the exact minimum is the lower end of).
    EXPECT_LE(exact, pathClearance(sampled, path) + kSegmentDistanceTolerance) << "trial " << trial;
  }
  // A single point: its clearance; an empty world: +infinity; no path: 0.
  const std::vector<Waypoint> point{{Vec3(1, 2, 3), Stage::Start}};
  EXPECT_EQ(pathClearance(world, point), world.clearance(Vec3(1, 2, 3)));
  const PrimitiveWorld empty({Vec3::Zero(), Vec3::Constant(20.0)}, {});
  EXPECT_EQ(pathClearance(empty, point), std::numeric_limits<double>::infinity());
  EXPECT_EQ(pathClearance(world, {}), 0.0);
}
