// The optional queries of CollisionWorld and ThreatField: their defaults (what VoxelWorld uses)
// and PrimitiveWorld's exact overrides answer alike, on random worlds and segments.
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/required_queries.hpp"
#include "gapf/world/voxel_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace gapf;
using namespace gapf::world;

namespace {

// Only the required queries of a PrimitiveWorld: every optional one takes its default.
using RequiredOnly = RequiredQueriesOf;

PrimitiveWorld randomWorld(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(2.0, 28.0), rad(0.5, 2.5), hgt(3.0, 15.0);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < 25; ++i) {
    Obstacle o;
    o.id = "o" + std::to_string(i);
    switch (i % 3) {
      case 0: o.shape = Shape::Sphere; o.p_W = Vec3(pos(rng), pos(rng), pos(rng) * 0.5); o.radius = rad(rng); break;
      case 1: o.shape = Shape::Column; o.cls = ObstacleClass::Pole; o.p_W = Vec3(pos(rng), pos(rng), 0); o.radius = 0.4 * rad(rng); o.height = hgt(rng); break;
      default: o.shape = Shape::Box; o.cls = ObstacleClass::Building; o.p_W = Vec3(pos(rng), pos(rng), 4); o.half_extents = Vec3(rad(rng), rad(rng), 4); break;
    }
    obstacles.push_back(o);
  }
  return PrimitiveWorld(Aabb{Vec3::Zero(), Vec3(30, 30, 20)}, obstacles);
}

}  // namespace

TEST(WorldQueries, SegmentBlockerAgreesWithIsSegmentFreeAndItsMarginHolds) {
  const PrimitiveWorld w = randomWorld(3);
  const RequiredOnly plain(w);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.5, 29.5), z(0.5, 19.5), unit(-1.0, 1.0);
  int blocked_with_margin = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vec3 a(u(rng), u(rng), z(rng)), b(u(rng), u(rng), z(rng));
    const double r = 0.5;
    const SegmentBlock exact = w.segmentBlocker(a, b, r);
    const SegmentBlock fallback = plain.segmentBlocker(a, b, r);
    EXPECT_EQ(exact.blocked, !w.isSegmentFree(a, b, r)) << trial;
    EXPECT_EQ(fallback.blocked, exact.blocked) << trial;
    EXPECT_EQ(fallback.stays_blocked_within, 0.0);
    if (!exact.blocked || !(exact.stays_blocked_within > 1e-3)) continue;
    ++blocked_with_margin;
    // An end moved by less than the margin keeps the segment blocked.
    for (int k = 0; k < 5; ++k) {
      const Vec3 d = Vec3(unit(rng), unit(rng), unit(rng)).normalized() * (0.99 * exact.stays_blocked_within);
      EXPECT_FALSE(w.isSegmentFree(a + d, b, r)) << trial;
    }
  }
  EXPECT_GT(blocked_with_margin, 20);  // the margins were exercised
}

TEST(WorldQueries, SegmentClearanceExactAgainstTheSampledDefault) {
  const PrimitiveWorld w = randomWorld(5);
  const RequiredOnly plain(w);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.5, 29.5), z(0.5, 19.5);
  const double inf = std::numeric_limits<double>::infinity(), spacing = 0.02;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 a(u(rng), u(rng), z(rng)), b(u(rng), u(rng), z(rng));
    const double exact = std::min(w.clearance(a), w.segmentClearance(a, b, inf, spacing));
    const double sampled = std::min(plain.clearance(a), plain.segmentClearance(a, b, inf, spacing));
    EXPECT_LE(exact, sampled + 1e-9) << trial;             // never above a sampled value
    EXPECT_LE(sampled, exact + spacing / 2 + 1e-9) << trial;  // and the samples come within spacing / 2
    // A bound below the minimum is returned as it is.
    EXPECT_EQ(w.segmentClearance(a, b, exact - 1.0, spacing), exact - 1.0);
    EXPECT_EQ(plain.segmentClearance(a, b, exact - 1.0, spacing), exact - 1.0);
  }
}

TEST(WorldQueries, SegmentsNearAPointAnswerAsIsSegmentFree) {
  const PrimitiveWorld w = randomWorld(7);
  const RequiredOnly plain(w);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(1.0, 29.0), z(1.0, 19.0), unit(-1.0, 1.0);
  NearSet near, none;
  int mismatches = 0, blocked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p(u(rng), u(rng), z(rng));
    const double reach = 3.0, r = 0.4;
    w.gatherNear(p, reach, r, near);
    plain.gatherNear(p, reach, r, none);
    EXPECT_TRUE(near.gathered);
    EXPECT_FALSE(none.gathered);
    for (int k = 0; k < 5; ++k) {
      const Vec3 a = p + Vec3(unit(rng), unit(rng), unit(rng)) * (reach / std::sqrt(3.0));
      const Vec3 b = p + Vec3(unit(rng), unit(rng), unit(rng)) * (reach / std::sqrt(3.0));
      const bool expected = w.isSegmentFree(a, b, r);
      blocked += expected ? 0 : 1;
      mismatches += w.isSegmentFreeNear(near, a, b, r) != expected ? 1 : 0;
      EXPECT_EQ(plain.isSegmentFreeNear(none, a, b, r), expected);
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(blocked, 50);
}

TEST(WorldQueries, ExactNearSetReMeasuresItsObstacles) {
  const PrimitiveWorld w = randomWorld(9);
  const RequiredOnly plain(w);
  EXPECT_TRUE(w.exactNearSet());
  EXPECT_FALSE(plain.exactNearSet());
  EXPECT_THROW((void)plain.nearObstacle(0, Vec3(1, 1, 1)), std::logic_error);
  std::vector<NearObstacle> near;
  const Vec3 p(15, 15, 5);
  w.nearObstacles(p, 100.0, near);
  ASSERT_FALSE(near.empty());
  for (const NearObstacle& e : near) {
    const NearObstacle again = w.nearObstacle(e.index, p);
    EXPECT_EQ(again.distance, e.distance);
    EXPECT_EQ(again.direction, e.direction);
    EXPECT_EQ(again.threat_distance, e.threat_distance);
  }
  // A voxel world keeps the defaults: its near set is one voxel.
  const VoxelWorld v = VoxelWorld::fromObstacles(w.obstacles(), w.bounds());
  EXPECT_FALSE(v.exactNearSet());
}
