// map.bt at real scale: a 1 km x 1 km x 120 m flight box with 200 obstacles at gapf
// run's 0.2 m voxels. The map is written sparsely, the octree reloads with
// octomap::OcTree::readBinary, and the voxel world read from it answers collision queries as the
// primitive truth at 1,000 seeded random points (outside the documented resolution band, where the
// voxel answer is the conservative one).
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/voxel_world.hpp"
#include "gapf/scene/scatter_world.hpp"

#include "quoted_figure.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

using namespace gapf;
namespace fs = std::filesystem;

namespace {

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(ObstacleMapScale, KilometreFlightBoxWrittenReloadedAndQueried) {
  const double res = 0.2, radius = 0.3;
  const gapf::Aabb box{Vec3(0, 0, 0), Vec3(1000, 1000, 120)};
  const std::vector<gapf::Obstacle> obstacles = scene::scatterWorld(200, 1000.0, 2026, "K");
  const fs::path dir = fs::path(::testing::TempDir()) / "gapf_map_scale";
  fs::remove_all(dir);
  const fs::path bt = dir / "map.bt";

  auto t0 = std::chrono::steady_clock::now();
  mapping::writeObstacleMap(obstacles, box, bt, res);
  const double write_s = secondsSince(t0);
  ASSERT_TRUE(fs::exists(bt));
  ASSERT_TRUE(fs::exists(gapf::world::VoxelWorld::sidecarPath(bt)));

  // OctoMap itself reads the tree back; the occupied volume is every obstacle's interior.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt.string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), res);
  std::size_t tree_voxels = 0;
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    if (tree.isNodeOccupied(*it)) {
      const std::size_t side = std::size_t{1} << (depth - static_cast<int>(it.getDepth()));
      tree_voxels += side * side * side;
    }
  for (const auto& o : obstacles) {
    const Vec3 inside = o.shape == gapf::Shape::Column ? Vec3(o.p_W + Vec3(0, 0, 0.5 * o.height)) : o.p_W;
    const octomap::OcTreeNode* node = tree.search(inside.x(), inside.y(), inside.z());
    ASSERT_NE(node, nullptr) << o.id;
    EXPECT_TRUE(tree.isNodeOccupied(node)) << o.id;
  }
  const octomap::OcTreeNode* sky = tree.search(500.0, 500.0, 100.0);
  EXPECT_TRUE(sky == nullptr || !tree.isNodeOccupied(sky));

  t0 = std::chrono::steady_clock::now();
  const gapf::world::VoxelWorld world = gapf::world::VoxelWorld::fromBt(bt);
  const double load_s = secondsSince(t0);
  EXPECT_EQ(world.occupiedVoxelCount(), tree_voxels);
  EXPECT_GT(world.distanceCellSize(), res);  // a kilometre grid: tiled, coarser field cells

  // 1,000 seeded points, half uniform in the box, half near a random obstacle.
  const gapf::world::PrimitiveWorld truth(box, obstacles);
  const double band = std::sqrt(3.0) * res;  // voxel clearance <= true clearance <= voxel + band
  std::mt19937_64 rng(7);
  int equal = 0, in_band = 0, inside = 0;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000; ++i) {
    Vec3 p;
    if (i % 2 == 0) {
      const double z = uniform(rng, 0, 120);  // named draws, z first (GCC's order; see scatter_world.cpp)
      const double y = uniform(rng, 0, 1000);
      const double x = uniform(rng, 0, 1000);
      p = Vec3(x, y, z);
    } else {
      const gapf::Aabb ob = obstacles[rng() % obstacles.size()].bounds().inflated(3.0);
      for (int a = 0; a < 3; ++a) p[a] = std::clamp(uniform(rng, ob.min[a], ob.max[a]), box.min[a], box.max[a]);
    }
    const double c = truth.clearance(p);
    const bool truth_free = truth.isFree(p, radius);
    const bool voxel_free = world.isFree(p, radius);
    if (voxel_free) {
      EXPECT_TRUE(truth_free) << p.transpose();  // never unsafe
    }
    if (c > radius + band || c <= radius) {
      EXPECT_EQ(voxel_free, truth_free) << p.transpose() << " clearance " << c;
    } else {
      ++in_band;
    }
    if (voxel_free == truth_free) ++equal;
    if (c < 0.0) {
      ++inside;
      EXPECT_TRUE(world.voxelAt(p)) << p.transpose();
    }
    if (c > band) {
      EXPECT_FALSE(world.voxelAt(p)) << p.transpose();
    }
    if (std::isfinite(c) && c < world.horizon() && c > 0.0) {
      const double vc = world.clearance(p);
      EXPECT_LE(vc, c + 1e-9);
      EXPECT_GE(vc, c - band - 1e-9);
    }
  }
  const double query_s = secondsSince(t0);
  EXPECT_GT(inside, 20);
  std::printf("[ scale ] 200 obstacles, 1 km x 1 km x 120 m at %.1f m: %zu occupied voxels; map.bt %.1f MB + sidecar "
              "%.1f MB written in %.2f s, read in %.2f s; 1000 points: %d equal to the truth, %d in the %.2f m "
              "resolution band (voxel answer: blocked), %d inside obstacles; %zu field tiles built (%zu cells of "
              "%.1f m), queries %.2f s\n",
              res, world.occupiedVoxelCount(), fs::file_size(bt) / 1e6,
              fs::file_size(gapf::world::VoxelWorld::sidecarPath(bt)) / 1e6, write_s, load_s, equal, in_band, band, inside,
              world.distanceTilesBuilt(), world.distanceFieldCells(), world.distanceCellSize(), query_s);
  // The figures planning/README-voxel.md ("Kilometre figures") quotes for this test (times and
  // memory there are measurements only).
  using gapf::testing::quotedFigure;
  const char* doc = "planning/README-voxel.md (test_obstacle_map_scale)";
  EXPECT_TRUE(quotedFigure(world.occupiedVoxelCount() / 1e6, 15.8, 0.05, std::string(doc) + ": occupied voxels [M]"));
  EXPECT_TRUE(quotedFigure(fs::file_size(bt) / 1e6, 0.6, 0.05, std::string(doc) + ": map.bt [MB]"));
  EXPECT_TRUE(quotedFigure(fs::file_size(gapf::world::VoxelWorld::sidecarPath(bt)) / 1e6, 4.7, 0.05, std::string(doc) + ": sidecar [MB]"));
  EXPECT_EQ(equal, 994) << doc << ": 994 of 1,000 answers equal the primitive world's";
  EXPECT_EQ(world.distanceTilesBuilt(), 247u) << doc << ": 247 tiles";
  EXPECT_TRUE(quotedFigure(world.distanceFieldCells() / 1e6, 5.1, 0.05, std::string(doc) + ": field cells [M]"));
  fs::remove_all(dir);
}
