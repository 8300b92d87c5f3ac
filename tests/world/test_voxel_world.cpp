// The voxel world (OctoMap + DynamicEDT3D) against brute force over its own voxel list: collisions,
// clearance, nearObstacles, segments, rasterised primitives and the .bt round trip.
#include "gapf/world/movingai.hpp"
#include "gapf/world/voxel_world.hpp"
#include "gapf/common/atomic_file.hpp"
#include "voxel_brute.hpp"
#include "obstacle_shapes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace gw = gapf::world;
namespace fs = std::filesystem;
using gapf::ObstacleClass;
using gapf::Vec3;

namespace {

const fs::path kMap = fs::path(GAPF_TEST_DATA_DIR) / "movingai" / "small.3dmap";
using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)

// Brute force, signed: outside, the distance to the union of the voxel cubes; inside, minus the
// distance to the nearest cube that is not occupied.
double bruteSigned(const Vec3& p, const std::set<Key>& occupied, double res) {
  const double out = bruteUnsigned(p, occupied, res);
  if (out > 0.0) return out;
  const Eigen::Vector3i c = gw::voxelIndexOf(p, res);
  double in = kInf;
  for (int x = c.x() - 12; x <= c.x() + 12; ++x)
    for (int y = c.y() - 12; y <= c.y() + 12; ++y)
      for (int z = c.z() - 12; z <= c.z() + 12; ++z)
        if (!occupied.count({x, y, z})) in = std::min(in, cubeDistance(p, Eigen::Vector3i(x, y, z), res));
  return -in;
}

// The small MovingAI map with voxels of `res` metres.
gw::VoxelWorld movingAiAt(double res) {
  gw::VoxelWorldConfig cfg;
  cfg.resolution = res;
  return gw::VoxelWorld::fromMovingAi(kMap, cfg);
}

std::set<Key> listedVoxels(const gw::MovingAiMap& map) {
  std::set<Key> s;
  for (const auto& v : map.blocked) s.insert(key(v));
  return s;
}

// The SPEC's simple world (S1-S10).
std::vector<gapf::Obstacle> simpleWorld() {
  auto sphere = [](const char* id, double x, double y, double z, double r, double conf) {
    return gapf::testing::sphereAt(ObstacleClass::Tree, Vec3(x, y, z), r, conf, id);
  };
  auto column = [](const char* id, ObstacleClass c, double x, double y, double r, double h, double conf) {
    return gapf::testing::columnAt(c, Vec3(x, y, 0.0), r, h, conf, id);
  };
  return {sphere("S1", 3, 3, 2, 1.0, 0.9),
          column("S2", ObstacleClass::Building, 5.5, 4.5, 1.2, 8, 0.95),
          sphere("S3", 7.5, 7.5, 5, 1.3, 0.8),
          column("S4", ObstacleClass::Pole, 9, 10, 0.4, 12, 0.85),
          sphere("S5", 11, 11, 7.5, 1.0, 0.75),
          column("S6", ObstacleClass::Sign, 12.5, 11.5, 0.6, 9, 0.9),
          column("S7", ObstacleClass::Building, 4, 8, 1.5, 10, 0.95),
          sphere("S8", 10, 6, 4, 1.2, 0.7),
          column("S9", ObstacleClass::Pole, 7, 11, 0.3, 14, 0.8),
          sphere("S10", 13.5, 13.5, 9, 0.7, 0.85)};
}
const gapf::Aabb kSimpleBounds{Vec3::Zero(), Vec3(15, 15, 15)};

double primitiveClearance(const std::vector<gapf::Obstacle>& obs, const Vec3& p) {
  double d = kInf;
  for (const auto& o : obs) d = std::min(d, gapf::surfaceDistance(o, p).distance);
  return d;
}

}  // namespace

TEST(VoxelWorld, CollisionsEqualTheVoxelList) {
  const gw::MovingAiMap map = gw::loadMovingAiMap(kMap);
  const std::set<Key> listed = listedVoxels(map);
  for (const double res : {1.0, 0.5}) {
    SCOPED_TRACE(res);
    const gw::VoxelWorld w = movingAiAt(res);
    EXPECT_EQ(w.bounds().min, Vec3::Zero());
    EXPECT_EQ(w.bounds().max, Vec3(8, 6, 5) * res);
    EXPECT_EQ(w.occupiedVoxelCount(), listed.size());
    std::set<Key> got;
    for (const auto& v : w.occupiedVoxels()) got.insert(key(v));
    EXPECT_EQ(got, listed);
    int free_count = 0;
    // Every voxel centre of the grid and of a layer around it (out of bounds is blocked).
    for (int x = -1; x <= map.size.x(); ++x)
      for (int y = -1; y <= map.size.y(); ++y)
        for (int z = -1; z <= map.size.z(); ++z) {
          const Eigen::Vector3i i(x, y, z);
          const bool in_grid = (i.array() >= 0).all() && (i.array() < map.size.array()).all();
          const bool blocked = !in_grid || listed.count(key(i)) > 0;
          const Vec3 c = gw::voxelCentre(i, res);
          EXPECT_EQ(w.isFree(c, 0.0), !blocked) << "voxel " << x << " " << y << " " << z;
          EXPECT_EQ(w.isOccupied(i), in_grid && listed.count(key(i)) > 0);
          EXPECT_EQ(w.voxelIndex(c), i);
          free_count += w.isFree(c, 0.0);
        }
    EXPECT_EQ(free_count, map.size.prod() - static_cast<int>(listed.size()));
    // Voxel attributes: the default class and confidence (Moving AI carries none).
    const auto info = w.voxelAt(gw::voxelCentre(Eigen::Vector3i(6, 1, 2), res));
    ASSERT_TRUE(info.has_value());
    EXPECT_EQ(info->cls, ObstacleClass::Building);
    EXPECT_DOUBLE_EQ(info->confidence, 1.0);
    EXPECT_FALSE(w.voxelAt(gw::voxelCentre(Eigen::Vector3i(3, 4, 1), res)).has_value());
  }
}

TEST(VoxelWorld, ClearanceAndNearObstaclesMatchBruteForce) {
  const gw::MovingAiMap map = gw::loadMovingAiMap(kMap);
  const std::set<Key> listed = listedVoxels(map);
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  cfg.max_distance = 1.5;  // small, so that the +infinity beyond the horizon is exercised
  cfg.default_class = ObstacleClass::Tree;
  cfg.default_confidence = 0.8;
  const gw::VoxelWorld w = gw::VoxelWorld::fromMovingAi(kMap, cfg);
  const double rho = gapf::threatDistance(ObstacleClass::Tree, 0.8);
  EXPECT_DOUBLE_EQ(w.maxThreatDistance(), rho);
  EXPECT_DOUBLE_EQ(w.horizon(), std::max(1.5, rho));
  std::mt19937_64 rng(7);
  const gapf::Aabb around = w.bounds().inflated(2.5);
  int inside = 0, beyond = 0, reported = 0, not_reported = 0;
  std::vector<gw::NearObstacle> near;
  const std::vector<Eigen::Vector3i> voxels(map.blocked.begin(), map.blocked.end());
  for (int trial = 0; trial < 3000; ++trial) {
    // Every tenth point inside a listed voxel, the others anywhere around the map.
    Vec3 p = uniformIn(rng, around);
    if (trial % 10 == 0) {
      const auto& v = voxels[std::uniform_int_distribution<size_t>(0, voxels.size() - 1)(rng)];
      const gapf::Aabb cube{v.cast<double>() * cfg.resolution, (v.cast<double>().array() + 1.0) * cfg.resolution};
      p = uniformIn(rng, cube);
    }
    const double brute = bruteSigned(p, listed, cfg.resolution);
    const double c = w.clearance(p);
    if (brute > w.horizon()) {
      EXPECT_EQ(c, kInf) << p.transpose() << " brute " << brute;
      ++beyond;
    } else {
      EXPECT_NEAR(c, brute, 1e-9) << p.transpose();
    }
    if (brute <= 0.0) ++inside;
    const double range = std::uniform_real_distribution<double>(0.0, 3.0)(rng);
    w.nearObstacles(p, range, near);
    if (brute <= std::min(range, w.horizon())) {
      ASSERT_EQ(near.size(), 1u) << p.transpose();
      ++reported;
      const gw::NearObstacle& o = near[0];
      EXPECT_NEAR(o.distance, brute, 1e-9);
      EXPECT_NEAR(o.direction.norm(), 1.0, 1e-9);
      EXPECT_EQ(o.cls, ObstacleClass::Tree);
      EXPECT_DOUBLE_EQ(o.threat_distance, rho);
      if (o.distance > 0.0) {
        // Stepping back along the direction lands on an occupied voxel's surface.
        EXPECT_NEAR(bruteSigned(p - o.distance * o.direction, listed, cfg.resolution), 0.0, 1e-9);
      }
    } else {
      EXPECT_TRUE(near.empty()) << p.transpose() << " brute " << brute << " range " << range;
      ++not_reported;
    }
    const double r = std::uniform_real_distribution<double>(0.0, 1.2)(rng);
    EXPECT_EQ(w.isFree(p, r), w.bounds().contains(p) && brute > r) << p.transpose() << " r " << r;
  }
  // The random points cover every case.
  EXPECT_GT(inside, 200);
  EXPECT_GT(beyond, 20);
  EXPECT_GT(reported, 200);
  EXPECT_GT(not_reported, 200);
}

// The EDT narrows the exact search; its own centre-to-centre distances must be close to exact
// for the lower bounds used in fast paths (README-voxel.md assumes an error below one voxel).
TEST(VoxelWorld, EdtCentreDistancesAreNearExact) {
  const gw::MovingAiMap map = gw::loadMovingAiMap(kMap);
  const gw::VoxelWorld w = gw::VoxelWorld::fromMovingAi(kMap);
  double worst = 0.0;
  for (int x = 0; x < map.size.x(); ++x)
    for (int y = 0; y < map.size.y(); ++y)
      for (int z = 0; z < map.size.z(); ++z) {
        const Vec3 c = gw::voxelCentre(Eigen::Vector3i(x, y, z), 1.0);
        double brute = kInf;
        for (const auto& v : map.blocked) brute = std::min(brute, (gw::voxelCentre(v, 1.0) - c).norm());
        const double e = w.edtDistance(c);
        if (std::isinf(e)) {
          EXPECT_GT(brute, w.horizon());
          continue;
        }
        worst = std::max(worst, std::abs(e - brute));
      }
  EXPECT_LT(worst, 0.5);
}

// A larger seeded random map (scattered voxels and solid blocks), so that the EDT's fast paths
// (lower bounds, "nothing within the horizon") meet many configurations.
TEST(VoxelWorld, RandomMapMatchesBruteForce) {
  std::mt19937_64 rng(21);
  const Eigen::Vector3i size(40, 36, 20);
  std::set<Key> occ;
  for (int i = 0; i < 250; ++i)
    occ.insert({int(rng() % 40), int(rng() % 36), int(rng() % 20)});
  for (int b = 0; b < 6; ++b) {
    const int x = int(rng() % 34), y = int(rng() % 30), z = int(rng() % 14);
    for (int i = x; i < x + 6; ++i)
      for (int j = y; j < y + 6; ++j)
        for (int k = z; k < z + 6; ++k) occ.insert({i, j, k});
  }
  std::vector<Eigen::Vector3i> voxels;
  for (const auto& [x, y, z] : occ) voxels.emplace_back(x, y, z);
  for (const double res : {1.0, 0.3}) {
    SCOPED_TRACE(res);
    gw::VoxelWorldConfig cfg;
    cfg.resolution = res;
    cfg.max_distance = 6.0 * res;
    const gapf::Aabb bounds{Vec3::Zero(), size.cast<double>() * res};
    const auto w = gw::VoxelWorld::fromVoxels(voxels, bounds, cfg);
    EXPECT_EQ(w.occupiedVoxels(), voxels);
    int far = 0;
    for (int trial = 0; trial < 1500; ++trial) {
      const Vec3 p = uniformIn(rng, bounds);
      const double brute = bruteUnsigned(p, occ, res);
      far += gapf::testing::expectClearanceAsBrute(w, p, brute) == BruteRange::Far ? 1 : 0;
      const double r = std::uniform_real_distribution<double>(0.0, 3.0 * res)(rng);
      EXPECT_EQ(w.isFree(p, r), brute > r) << p.transpose() << " r " << r;
      const Vec3 centre = gw::voxelCentre(gw::voxelIndexOf(p, res), res);
      double centre_brute = kInf;
      for (const auto& v : voxels) centre_brute = std::min(centre_brute, (gw::voxelCentre(v, res) - centre).norm());
      const double e = w.edtDistance(p);
      if (std::isfinite(e)) {
        // Never an overestimate (the fast paths' lower bounds need that); exact-ish within the
        // horizon (beyond it DynamicEDT3D clamps at its own maximum, an underestimate).
        EXPECT_LE(e, centre_brute + 0.5 * res) << "edt " << e << " brute " << centre_brute;
        if (centre_brute <= w.horizon()) {
          EXPECT_NEAR(e, centre_brute, 0.5 * res);
        }
      }
    }
    EXPECT_GT(far, 10);
  }
}

TEST(VoxelWorld, SegmentsThroughVoxelsAreBlocked) {
  const gw::VoxelWorld w = gw::VoxelWorld::fromMovingAi(kMap);
  // Across the wall x = 3 at y = 2: blocked.
  EXPECT_FALSE(w.isSegmentFree(Vec3(2.5, 2.5, 1.5), Vec3(4.5, 2.5, 1.5), 0.0));
  // Through the hole (3, 4, 1): 0.5 m from its sides, so free with 0.3 m but not with 0.6 m.
  EXPECT_TRUE(w.isSegmentFree(Vec3(2.5, 4.5, 1.5), Vec3(4.5, 4.5, 1.5), 0.3));
  EXPECT_FALSE(w.isSegmentFree(Vec3(2.5, 4.5, 1.5), Vec3(4.5, 4.5, 1.5), 0.6));
  // Over the wall in free space.
  EXPECT_TRUE(w.isSegmentFree(Vec3(1.5, 1.5, 3.5), Vec3(5.5, 3.5, 4.5), 0.3));
  // Leaving the bounds is blocked.
  EXPECT_FALSE(w.isSegmentFree(Vec3(4.5, 4.5, 4.5), Vec3(4.5, 4.5, 5.5), 0.0));
  // A degenerate segment is a point.
  EXPECT_TRUE(w.isSegmentFree(Vec3(4.5, 4.5, 4.5), Vec3(4.5, 4.5, 4.5), 0.3));
  EXPECT_FALSE(w.isSegmentFree(Vec3(3.5, 0.5, 0.5), Vec3(3.5, 0.5, 0.5), 0.0));
}

TEST(VoxelWorld, SegmentsAreConservativeAndTight) {
  const std::set<Key> listed = listedVoxels(gw::loadMovingAiMap(kMap));
  for (const double res : {1.0, 0.5}) {
    SCOPED_TRACE(res);
    const gw::VoxelWorld w = movingAiAt(res);
    std::mt19937_64 rng(11);
    int free_count = 0, blocked_count = 0;
    for (int trial = 0; trial < 400; ++trial) {
      const Vec3 a = uniformIn(rng, w.bounds());
      const Vec3 b = uniformIn(rng, w.bounds());
      const double r = std::uniform_real_distribution<double>(0.0, 0.6)(rng) * res;
      const double len = (b - a).norm();
      const double spacing = 4e-3 * res;
      const int steps = static_cast<int>(std::ceil(len / spacing));
      double min_d = kInf;
      for (int k = 0; k <= steps; ++k) min_d = std::min(min_d, bruteUnsigned(a + (b - a) * (double(k) / steps), listed, res));
      const bool free = w.isSegmentFree(a, b, r);
      free_count += free;
      blocked_count += !free;
      if (free) {  // conservative
        EXPECT_GT(min_d, r) << a.transpose() << " -> " << b.transpose() << " r " << r;
      }
      // Tight: only segments that come within r + res/8 (+ sampling) may be refused.
      if (min_d > r + res / 8.0 + spacing) {
        EXPECT_TRUE(free) << a.transpose() << " -> " << b.transpose() << " r " << r;
      }
    }
    EXPECT_GT(free_count, 40);
    EXPECT_GT(blocked_count, 40);
  }
}

TEST(VoxelWorld, RasterisedPrimitivesContainTheObstacles) {
  const auto obs = simpleWorld();
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.25;
  const gw::VoxelWorld w = gw::VoxelWorld::fromObstacles(obs, kSimpleBounds, cfg);
  EXPECT_EQ(w.bounds().max, Vec3(15, 15, 15));
  EXPECT_GT(w.occupiedVoxelCount(), 1000u);
  std::mt19937_64 rng(3);
  const double slack = std::sqrt(3.0) * cfg.resolution;
  int inside = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Vec3 p = uniformIn(rng, kSimpleBounds);
    const double prim = primitiveClearance(obs, p);
    const double vox = w.clearance(p);
    if (prim > w.horizon()) continue;
    if (prim <= 0.0) {
      ++inside;
      EXPECT_LE(vox, 0.0) << p.transpose();  // every obstacle point is in the voxel union
      EXPECT_FALSE(w.isFree(p, 0.0));
    } else {
      EXPECT_LE(vox, prim + 1e-9) << p.transpose();
      EXPECT_GE(vox, prim - slack - 1e-9) << p.transpose();
    }
  }
  EXPECT_GT(inside, 30);
  // Classes and confidences per voxel.
  auto at = [&](const Vec3& p) {
    const auto v = w.voxelAt(p);
    EXPECT_TRUE(v.has_value()) << p.transpose();
    return v.value_or(gw::VoxelInfo{});
  };
  EXPECT_EQ(at(Vec3(3, 3, 2)).cls, ObstacleClass::Tree);
  EXPECT_DOUBLE_EQ(at(Vec3(3, 3, 2)).confidence, 0.9);
  EXPECT_EQ(at(Vec3(5.5, 4.5, 4)).cls, ObstacleClass::Building);
  EXPECT_DOUBLE_EQ(at(Vec3(5.5, 4.5, 4)).confidence, 0.95);
  EXPECT_EQ(at(Vec3(9, 10, 6)).cls, ObstacleClass::Pole);
  EXPECT_EQ(at(Vec3(12.5, 11.5, 8.9)).cls, ObstacleClass::Sign);
  EXPECT_DOUBLE_EQ(at(Vec3(10, 6, 4)).threat_distance, gapf::threatDistance(ObstacleClass::Tree, 0.7));
  // A thin pole (r 0.3 at 0.25 m voxels) is still there.
  EXPECT_FALSE(w.isFree(Vec3(7, 11, 13.9), 0.0));
  double max_rho = 0.0;
  for (const auto& o : obs) max_rho = std::max(max_rho, gapf::threatDistance(o.cls, o.confidence));
  EXPECT_DOUBLE_EQ(w.maxThreatDistance(), max_rho);
  std::vector<gw::NearObstacle> near;
  w.nearObstacles(Vec3(10, 6, 5.6), 3.0, near);  // above S8 (top at z 5.2)
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].cls, ObstacleClass::Tree);
  EXPECT_GT(near[0].direction.z(), 0.9);
}

TEST(VoxelWorld, OverlapsKeepTheLargestThreatDistance) {
  gapf::Obstacle a;
  a.id = "A";
  a.shape = gapf::Shape::Box;
  a.cls = ObstacleClass::Building;
  a.confidence = 1.0;
  a.p_W = Vec3(2, 2, 2);
  a.half_extents = Vec3(1, 1, 1);
  gapf::Obstacle b = a;
  b.id = "B";
  b.cls = ObstacleClass::Tree;
  b.confidence = 0.5;
  b.p_W = Vec3(3, 2, 2);
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  const gapf::Aabb bounds{Vec3::Zero(), Vec3(5, 5, 5)};
  const auto w = gw::VoxelWorld::fromObstacles({a, b}, bounds, cfg);
  EXPECT_EQ(w.voxelAt(Vec3(1.2, 2, 2))->cls, ObstacleClass::Building);  // A only
  EXPECT_EQ(w.voxelAt(Vec3(2.6, 2, 2))->cls, ObstacleClass::Tree);      // both: Tree's rho 3 > 1
  EXPECT_EQ(w.voxelAt(Vec3(3.8, 2, 2))->cls, ObstacleClass::Tree);      // B only
  // Exact box rasterisation: 2 m cubes aligned with the lattice, union 3 x 2 x 2 m.
  EXPECT_EQ(w.occupiedVoxelCount(), 6u * 4u * 4u);
  // A malformed obstacle names itself.
  gapf::Obstacle bad = a;
  bad.id = "broken";
  bad.shape = gapf::Shape::Sphere;
  bad.radius = -1.0;
  try {
    (void)gw::VoxelWorld::fromObstacles({a, bad}, bounds, cfg);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos) << e.what();
  }
}

TEST(VoxelWorld, BtRoundTripKeepsOccupancyAndClasses) {
  const auto obs = simpleWorld();
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  const gw::VoxelWorld w = gw::VoxelWorld::fromObstacles(obs, kSimpleBounds, cfg);
  const fs::path dir = freshDir("gapf_voxel_bt");
  const fs::path bt = dir / "simple.bt";
  w.saveBt(bt);
  ASSERT_TRUE(fs::exists(bt));
  ASSERT_TRUE(fs::exists(gw::VoxelWorld::sidecarPath(bt)));
  // Atomic writes leave nothing else behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);

  const gw::VoxelWorld back = gw::VoxelWorld::fromBt(bt);
  EXPECT_DOUBLE_EQ(back.resolution(), 0.5);
  EXPECT_EQ(back.bounds().min, w.bounds().min);
  EXPECT_EQ(back.bounds().max, w.bounds().max);
  const auto voxels = w.occupiedVoxels();
  ASSERT_EQ(back.occupiedVoxels(), voxels);
  for (const auto& v : voxels) {
    const auto x = w.voxel(v), y = back.voxel(v);
    ASSERT_TRUE(y.has_value());
    EXPECT_EQ(x->cls, y->cls);
    EXPECT_DOUBLE_EQ(x->confidence, y->confidence);
  }
  EXPECT_DOUBLE_EQ(back.maxThreatDistance(), w.maxThreatDistance());
  std::mt19937_64 rng(5);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = uniformIn(rng, kSimpleBounds);
    EXPECT_EQ(back.clearance(p), w.clearance(p));
  }

  // Without the sidecar a .bt is occupancy only: default class, bounds = the tree's box.
  fs::remove(gw::VoxelWorld::sidecarPath(bt));
  gw::VoxelWorldConfig plain;
  plain.default_class = ObstacleClass::Sign;
  plain.default_confidence = 0.6;
  const gw::VoxelWorld bare = gw::VoxelWorld::fromBt(bt, plain);
  ASSERT_EQ(bare.occupiedVoxels(), voxels);
  for (const auto& v : voxels) {
    EXPECT_EQ(bare.voxel(v)->cls, ObstacleClass::Sign);
    EXPECT_DOUBLE_EQ(bare.voxel(v)->confidence, 0.6);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(bare.bounds().min[a], kSimpleBounds.min[a]);
    EXPECT_LE(bare.bounds().max[a], kSimpleBounds.max[a] + 0.5);
  }
  for (const auto& v : voxels) EXPECT_TRUE(bare.bounds().contains(bare.voxelCentre(v)));
  fs::remove_all(dir);
}

TEST(VoxelWorld, MovingAiRoundTripThroughBt) {
  const gw::VoxelWorld w = gw::VoxelWorld::fromMovingAi(kMap);
  const fs::path dir = freshDir("gapf_voxel_bt_mai");
  w.saveBt(dir / "small.bt");
  const gw::VoxelWorld back = gw::VoxelWorld::fromBt(dir / "small.bt");
  EXPECT_EQ(back.occupiedVoxels(), w.occupiedVoxels());
  EXPECT_EQ(back.bounds().max, w.bounds().max);
  fs::remove_all(dir);
}

TEST(VoxelWorld, BadInputsGiveClearErrors) {
  const fs::path dir = freshDir("gapf_voxel_errors");
  EXPECT_THROW((void)gw::VoxelWorld::fromBt(dir / "missing.bt"), std::runtime_error);
  {
    std::ofstream(dir / "junk.bt") << "not an octree\n";
  }
  EXPECT_THROW((void)gw::VoxelWorld::fromBt(dir / "junk.bt"), std::runtime_error);
  // A damaged sidecar names itself and the line.
  const gw::VoxelWorld w = gw::VoxelWorld::fromMovingAi(kMap);
  w.saveBt(dir / "w.bt");
  {
    std::ofstream(gw::VoxelWorld::sidecarPath(dir / "w.bt")) << "gapf-voxel-classes 1\nresolution 1\nbounds 0 0\n";
  }
  try {
    (void)gw::VoxelWorld::fromBt(dir / "w.bt");
    ADD_FAILURE() << "no exception";
  } catch (const gapf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("w.bt.classes:3:"), std::string::npos) << e.what();
  }
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.0;
  EXPECT_THROW((void)gw::VoxelWorld::fromMovingAi(kMap, cfg), std::invalid_argument);
  cfg.resolution = 1.0;
  cfg.max_cells = 100;
  try {
    (void)gw::VoxelWorld::fromMovingAi(kMap, cfg);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_cells"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)gw::VoxelWorld::fromMovingAi(dir / "missing.3dmap"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(VoxelWorld, EmptyWorldIsFreeEverywhereInside) {
  const gapf::Aabb bounds{Vec3::Zero(), Vec3(4, 4, 4)};
  const auto w = gw::VoxelWorld::fromVoxels({}, bounds);
  EXPECT_EQ(w.occupiedVoxelCount(), 0u);
  EXPECT_EQ(w.clearance(Vec3(2, 2, 2)), kInf);
  EXPECT_DOUBLE_EQ(w.maxThreatDistance(), 0.0);
  EXPECT_TRUE(w.isFree(Vec3(2, 2, 2), 1.0));
  EXPECT_FALSE(w.isFree(Vec3(2, 2, 4.1), 0.0));
  EXPECT_TRUE(w.isSegmentFree(Vec3(0, 0, 0), Vec3(4, 4, 4), 0.3));
  // An empty tree round-trips through the sidecar's bounds.
  const fs::path dir = freshDir("gapf_voxel_empty");
  w.saveBt(dir / "empty.bt");
  const auto back = gw::VoxelWorld::fromBt(dir / "empty.bt");
  EXPECT_EQ(back.occupiedVoxelCount(), 0u);
  EXPECT_EQ(back.bounds().max, bounds.max);
  fs::remove(gw::VoxelWorld::sidecarPath(dir / "empty.bt"));
  EXPECT_THROW((void)gw::VoxelWorld::fromBt(dir / "empty.bt"), gapf::InputError);  // bounds unknown
  fs::remove_all(dir);
}

// Queries are const and read-only: two threads get exactly the serial answers.
TEST(VoxelWorld, ConcurrentQueriesMatchSerial) {
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  const gw::VoxelWorld w = gw::VoxelWorld::fromObstacles(simpleWorld(), kSimpleBounds, cfg);
  std::mt19937_64 rng(9);
  std::vector<Vec3> pts(2000);
  for (auto& p : pts) p = uniformIn(rng, kSimpleBounds);
  std::vector<double> serial(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) serial[i] = w.clearance(pts[i]) + (w.isFree(pts[i], 0.3) ? 1000.0 : 0.0);
  std::vector<double> par(pts.size());
  auto work = [&](size_t begin) {
    for (size_t i = begin; i < pts.size(); i += 2) par[i] = w.clearance(pts[i]) + (w.isFree(pts[i], 0.3) ? 1000.0 : 0.0);
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(par, serial);
}

// A world whose distance field is built on the first query (gapf run's map.bt) answers exactly
// as an eager one, also when two threads race to build it.
TEST(VoxelWorld, LazyDistanceFieldAnswersAsTheEagerOne) {
  gw::VoxelWorldConfig eager_cfg;
  eager_cfg.resolution = 0.5;
  gw::VoxelWorldConfig lazy_cfg = eager_cfg;
  lazy_cfg.eager_distance_field = false;
  const gw::VoxelWorld eager = gw::VoxelWorld::fromObstacles(simpleWorld(), kSimpleBounds, eager_cfg);
  const gw::VoxelWorld lazy = gw::VoxelWorld::fromObstacles(simpleWorld(), kSimpleBounds, lazy_cfg);
  std::mt19937_64 rng(11);
  std::vector<Vec3> pts(2000);
  for (auto& p : pts) p = uniformIn(rng, kSimpleBounds);
  std::vector<double> expected(pts.size()), got(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) expected[i] = eager.clearance(pts[i]) + eager.edtDistance(pts[i]);
  auto work = [&](size_t begin) {
    for (size_t i = begin; i < pts.size(); i += 2) got[i] = lazy.clearance(pts[i]) + lazy.edtDistance(pts[i]);
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(got, expected);

  // Saved before any query, it writes the same file.
  const fs::path dir = freshDir("gapf_voxel_lazy");
  const gw::VoxelWorld fresh = gw::VoxelWorld::fromObstacles(simpleWorld(), kSimpleBounds, lazy_cfg);
  fresh.saveBt(dir / "lazy.bt");
  eager.saveBt(dir / "eager.bt");
  EXPECT_EQ(gapf::readFile(dir / "lazy.bt"), gapf::readFile(dir / "eager.bt"));
  fs::remove_all(dir);
}
