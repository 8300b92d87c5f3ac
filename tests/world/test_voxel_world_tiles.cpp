// The tiled distance field (kilometre grids: DynamicEDT3D per tile, built on demand, coarser
// cells) answers exactly as brute force over the voxel list, and as the single field, on a small
// world forced to tile (VoxelWorldConfig::single_field_cells = 0).
#include "gapf/world/voxel_world.hpp"
#include "voxel_brute.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <thread>
#include <tuple>
#include <vector>

namespace gw = gapf::world;
using gapf::Vec3;

namespace {

using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)

// Scattered voxels and solid blocks (some of them whole, aligned bricks) over 100 x 90 x 40.
std::set<Key> randomVoxels(std::mt19937_64& rng) {
  std::set<Key> occ;
  for (int i = 0; i < 300; ++i) occ.insert({int(rng() % 100), int(rng() % 90), int(rng() % 40)});
  for (int b = 0; b < 8; ++b) {
    const int x = int(rng() % 80), y = int(rng() % 70), z = int(rng() % 24);
    const int s = 6 + int(rng() % 12);
    for (int i = x; i < x + s; ++i)
      for (int j = y; j < y + s; ++j)
        for (int k = z; k < z + s && k < 40; ++k) occ.insert({i, j, k});
  }
  return occ;
}

}  // namespace

TEST(VoxelWorldTiles, TiledFieldMatchesBruteForceAndTheSingleField) {
  std::mt19937_64 rng(5);
  const std::set<Key> occ = randomVoxels(rng);
  std::vector<Eigen::Vector3i> voxels;
  for (const auto& [x, y, z] : occ) voxels.emplace_back(x, y, z);
  const double res = 0.5;
  const gapf::Aabb bounds{Vec3(-0.3, 0.0, 0.0), Vec3(50.0, 45.0, 20.0)};  // not on the brick lattice
  gw::VoxelWorldConfig single_cfg;
  single_cfg.resolution = res;
  single_cfg.max_distance = 3.0;
  const auto single = gw::VoxelWorld::fromVoxels(voxels, bounds, single_cfg);
  EXPECT_DOUBLE_EQ(single.distanceCellSize(), res);
  for (const int f : {1, 2, 4, 8}) {
    SCOPED_TRACE(f);
    gw::VoxelWorldConfig cfg = single_cfg;
    cfg.single_field_cells = 0.0;  // tile this small world
    cfg.distance_cell_voxels = f;
    cfg.eager_distance_field = false;
    const auto w = gw::VoxelWorld::fromVoxels(voxels, bounds, cfg);
    EXPECT_DOUBLE_EQ(w.distanceCellSize(), f * res);
    EXPECT_EQ(w.occupiedVoxels(), single.occupiedVoxels());
    EXPECT_EQ(w.distanceTilesBuilt(), 0u);  // on demand
    int far = 0, near = 0;
    std::mt19937_64 q(11);
    for (int trial = 0; trial < 800; ++trial) {
      const Vec3 p = uniformIn(q, bounds);
      const double brute = bruteUnsigned(p, occ, res);
      const double c = w.clearance(p);
      const BruteRange range = gapf::testing::expectClearanceAsBrute(w, p, brute);
      far += range == BruteRange::Far ? 1 : 0;
      near += range == BruteRange::Near ? 1 : 0;
      EXPECT_EQ(c, single.clearance(p)) << p.transpose();
      const double r = std::uniform_real_distribution<double>(0.0, 3.0)(q);
      EXPECT_EQ(w.isFree(p, r), brute > r) << p.transpose() << " r " << r;
      // Segments: true must mean free along the whole segment (dense check against the single
      // field's exact clearance, itself checked against brute force in test_voxel_world.cpp).
      const Vec3 b = p + Vec3(std::uniform_real_distribution<double>(-6, 6)(q),
                              std::uniform_real_distribution<double>(-6, 6)(q),
                              std::uniform_real_distribution<double>(-3, 3)(q));
      if (bounds.contains(b) && w.isSegmentFree(p, b, 0.3)) {
        for (int s = 0; s <= 200; ++s) {
          const Vec3 x = p + (b - p) * (s / 200.0);
          EXPECT_GT(single.clearance(x), 0.3) << p.transpose() << " -> " << b.transpose();
        }
      }
    }
    EXPECT_GT(far, 30);
    EXPECT_GT(near, 30);
    if (f <= 4) {
      EXPECT_GT(w.distanceTilesBuilt(), 1u);  // 8: one 64 m tile covers the world
    }
  }
}

// Threads racing to build the same tiles get the serial answers.
TEST(VoxelWorldTiles, ConcurrentFirstQueriesMatchSerial) {
  std::mt19937_64 rng(8);
  const std::set<Key> occ = randomVoxels(rng);
  std::vector<Eigen::Vector3i> voxels;
  for (const auto& [x, y, z] : occ) voxels.emplace_back(x, y, z);
  const gapf::Aabb bounds{Vec3::Zero(), Vec3(50.0, 45.0, 20.0)};
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  cfg.single_field_cells = 0.0;
  const auto serial = gw::VoxelWorld::fromVoxels(voxels, bounds, cfg);
  const auto racing = gw::VoxelWorld::fromVoxels(voxels, bounds, cfg);
  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) pts.push_back(uniformIn(rng, bounds));
  std::vector<double> expected(pts.size()), got(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) expected[i] = serial.clearance(pts[i]) + (serial.isFree(pts[i], 0.4) ? 1 : 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < pts.size(); i += 4)
        got[i] = racing.clearance(pts[i]) + (racing.isFree(pts[i], 0.4) ? 1 : 0);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(got, expected);
  EXPECT_EQ(racing.distanceTilesBuilt(), serial.distanceTilesBuilt());
}
