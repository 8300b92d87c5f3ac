// The primitive world's queries against brute force (tests/support/independent_checker.hpp).
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gapf;
using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::world;

namespace {

std::vector<Obstacle> randomObstacles(int n, double size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, size), rad(0.2, 2.0), hgt(1.0, 20.0), conf(0.3, 1.0);
  std::vector<Obstacle> out;
  for (int i = 0; i < n; ++i) {
    Obstacle o;
    o.id = "r" + std::to_string(i);
    o.confidence = conf(rng);
    switch (i % 3) {
      case 0: o.shape = Shape::Sphere; o.cls = ObstacleClass::Tree; o.p_W = Vec3(pos(rng), pos(rng), pos(rng) * 0.3); o.radius = rad(rng); break;
      case 1: o.shape = Shape::Column; o.cls = ObstacleClass::Pole; o.p_W = Vec3(pos(rng), pos(rng), 0); o.radius = rad(rng) * 0.5; o.height = hgt(rng); break;
      default: o.shape = Shape::Box; o.cls = ObstacleClass::Building; o.p_W = Vec3(pos(rng), pos(rng), 3); o.half_extents = Vec3(rad(rng), rad(rng), 3); break;
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace

TEST(PrimitiveWorld, SurfaceDistanceOfEachShape) {
  Obstacle s{.id = "s", .shape = Shape::Sphere, .p_W = Vec3(0, 0, 0), .radius = 1.0};
  EXPECT_NEAR(surfaceDistance(s, Vec3(3, 0, 0)).distance, 2.0, 1e-12);
  EXPECT_NEAR(surfaceDistance(s, Vec3(0.5, 0, 0)).distance, -0.5, 1e-12);
  Obstacle c{.id = "c", .shape = Shape::Column, .p_W = Vec3(0, 0, 0), .radius = 1.0, .height = 5.0};
  EXPECT_NEAR(surfaceDistance(c, Vec3(4, 0, 2)).distance, 3.0, 1e-12);     // beside
  EXPECT_NEAR(surfaceDistance(c, Vec3(0, 0, 7)).distance, 2.0, 1e-12);     // above
  EXPECT_NEAR(surfaceDistance(c, Vec3(4, 0, 9)).distance, 5.0, 1e-12);     // above the rim: 3-4-5
  EXPECT_TRUE(surfaceDistance(c, Vec3(4, 0, 2)).direction.isApprox(Vec3(1, 0, 0)));
  EXPECT_NEAR(surfaceDistance(c, Vec3(0.5, 0, 2)).distance, -0.5, 1e-12);  // inside, nearest the side
  Obstacle b{.id = "b", .shape = Shape::Box, .p_W = Vec3(0, 0, 0), .half_extents = Vec3(1, 2, 3)};
  EXPECT_NEAR(surfaceDistance(b, Vec3(0, 5, 0)).distance, 3.0, 1e-12);
  EXPECT_NEAR(surfaceDistance(b, Vec3(0, 0, 2.5)).distance, -0.5, 1e-12);
  EXPECT_TRUE(surfaceDistance(b, Vec3(0, 0, 2.5)).direction.isApprox(Vec3(0, 0, 1)));
}

TEST(PrimitiveWorld, NearObstaclesEqualsBruteForceOn1000Obstacles) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto obstacles = randomObstacles(1000, 100.0, seed);
    const PrimitiveWorld world({Vec3::Zero(), Vec3::Constant(100.0)}, obstacles);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> u(-5.0, 105.0), r(0.0, 8.0);
    std::vector<NearObstacle> near;
    for (int q = 0; q < 500; ++q) {
      const Vec3 p(u(rng), u(rng), u(rng) * 0.3);
      const double range = r(rng);
      world.nearObstacles(p, range, near);
      std::vector<int> expected;
      for (int i = 0; i < static_cast<int>(obstacles.size()); ++i)
        if (gapf::testing::bruteDistance(obstacles[i], p) <= range && surfaceDistance(obstacles[i], p).distance <= range) expected.push_back(i);
      std::vector<int> got;
      for (const auto& n : near) {
        got.push_back(n.index);
        EXPECT_NEAR(std::max(0.0, n.distance), gapf::testing::bruteDistance(obstacles[n.index], p), 1e-9);
        EXPECT_DOUBLE_EQ(n.threat_distance, threatDistance(obstacles[n.index].cls, obstacles[n.index].confidence));
      }
      ASSERT_EQ(got, expected) << "seed " << seed << " query " << q;
      EXPECT_NEAR(std::max(0.0, world.clearance(p)), gapf::testing::bruteClearance(obstacles, p), 1e-9);
    }
  }
}

// Short-range queries go through the near grid (cells listing the obstacles near them); it must
// answer exactly what a scan of every obstacle answers, in sparse, crowded and flat kilometre
// worlds, at cell boundaries and on the bounds' faces.
TEST(PrimitiveWorld, NearGridAnswersEqualAFullScan) {
  struct Case { int n; Aabb bounds; double size; };
  const Case cases[] = {
      {26, {Vec3::Zero(), Vec3::Constant(30.0)}, 30.0},
      {3000, {Vec3::Zero(), Vec3::Constant(60.0)}, 60.0},  // crowded cells fall back to the BVH
      {400, {Vec3::Zero(), Vec3(2000.0, 2000.0, 40.0)}, 2000.0},  // flat: coarser cells
  };
  for (const Case& c : cases) {
    const auto obstacles = randomObstacles(c.n, c.size, 7);
    const PrimitiveWorld world(c.bounds, obstacles);
    const double range = world.maxThreatDistance() + 0.3;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<NearObstacle> near;
    for (int q = 0; q < 3000; ++q) {
      Vec3 p = c.bounds.min + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(c.bounds.max - c.bounds.min);
      if (q % 10 == 0) p = p.array().round();        // on cell and grid boundaries
      if (q % 17 == 0) p.x() = c.bounds.max.x();       // on a face of the bounds
      const double r = q % 3 == 0 ? range + 1.0 : range * u(rng);
      world.nearObstacles(p, r, near);
      std::vector<int> expected, got;
      for (int i = 0; i < c.n; ++i)
        if (surfaceDistance(obstacles[static_cast<size_t>(i)], p).distance <= r) expected.push_back(i);
      for (const auto& o : near) {
        got.push_back(o.index);
        EXPECT_EQ(o.distance, surfaceDistance(obstacles[static_cast<size_t>(o.index)], p).distance);
      }
      ASSERT_EQ(got, expected) << c.n << " obstacles, query " << q;
    }
  }
}

TEST(PrimitiveWorld, PointAndSegmentCollisionEqualBruteForce) {
  const auto obstacles = randomObstacles(300, 40.0, 7);
  const PrimitiveWorld world({Vec3::Zero(), Vec3::Constant(40.0)}, obstacles);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 40.0), dir(-3.0, 3.0);
  const double radius = 0.3;
  int free_segments = 0, blocked_segments = 0;
  for (int q = 0; q < 2000; ++q) {
    const Vec3 a(u(rng), u(rng), u(rng) * 0.5);
    const Vec3 b = (a + Vec3(dir(rng), dir(rng), dir(rng))).cwiseMax(0.0).cwiseMin(40.0);
    EXPECT_EQ(world.isFree(a, radius), gapf::testing::bruteClearance(obstacles, a) > radius);
    // Brute force: samples every 1 mm (over the obstacles whose box comes within reach of the
    // segment's box); skip the ambiguous band within 2 mm of the radius.
    std::vector<Obstacle> reach;
    const Aabb seg{a.cwiseMin(b).array() - radius - 0.01, a.cwiseMax(b).array() + radius + 0.01};
    for (const auto& o : obstacles) {
      const Aabb ob = o.bounds();
      if ((ob.min.array() <= seg.max.array()).all() && (ob.max.array() >= seg.min.array()).all()) reach.push_back(o);
    }
    const int samples = std::max(1, static_cast<int>((b - a).norm() / 1e-3));
    double closest = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= samples; ++k)
      closest = std::min(closest, gapf::testing::bruteClearance(reach, a + (b - a) * (double(k) / samples)));
    if (std::abs(closest - radius) < 2e-3) continue;
    const bool expected_free = closest > radius;
    EXPECT_EQ(world.isSegmentFree(a, b, radius), expected_free) << "segment " << q;
    (expected_free ? free_segments : blocked_segments)++;
  }
  EXPECT_GT(free_segments, 100);
  EXPECT_GT(blocked_segments, 100);
}

TEST(PrimitiveWorld, OutOfBoundsIsNeverFree) {
  const PrimitiveWorld world({Vec3::Zero(), Vec3::Constant(10.0)}, {});
  EXPECT_TRUE(world.isFree(Vec3(5, 5, 5), 0.3));
  EXPECT_FALSE(world.isFree(Vec3(-0.1, 5, 5), 0.3));
  EXPECT_FALSE(world.isSegmentFree(Vec3(5, 5, 5), Vec3(11, 5, 5), 0.3));
}

TEST(PrimitiveWorld, RejectsMalformedObstacles) {
  Obstacle bad{.id = "x", .shape = Shape::Sphere, .confidence = 1.0, .p_W = Vec3(1, 1, 1), .radius = -1.0};
  try {
    PrimitiveWorld({Vec3::Zero(), Vec3::Constant(10.0)}, {bad});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("r "), std::string::npos) << e.what();
  }
}
