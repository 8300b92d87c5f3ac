// The mapping loop end to end on a synthetic flight, then map.bt: written atomically, read back
// by OctoMap (through world::VoxelWorld::fromBt) with the obstacles occupied.
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/world/voxel_world.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace gapf;
using namespace gapf::mapping;
namespace fs = std::filesystem;

TEST(ObstacleMap, FlightToFusedObstaclesToOctomap) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(960, 540, 75);
  const std::vector<gapf::Obstacle> truth{
      test::column(ObstacleClass::Pole, Vec3(-4, 35, 0), 0.3, 11, 0.8),
      test::tree(Vec3(6, 45, 6), 2.0, 0.9),
      test::building(Vec3(-12, 60, 7), Vec3(4, 4, 7), 0.95)};
  LiftConfig lift;
  lift.max_range_m = 100.0;
  lift.tree_canopy_aspect = 1.0;  // the test tree is a sphere
  ObstacleMapper mapper(k, lift);
  std::vector<Vec3> cameras;
  for (int i = 0; i < 25; ++i) {
    const Transform T = cameraPose(Vec3(0.5 * i, -10 + 1.2 * i, 28), 0, -35, 0);
    cameras.push_back(T.translation());
    std::vector<Detection2D> dets;
    for (const auto& o : truth)
      if (auto b = test::boxOf(o, k, T); b && test::insideImage(*b, k)) dets.push_back(*b);
    dets.push_back(Detection2D{10, 10, 60, 40, ObstacleClass::Sign, 0.5});  // ~130 m away: beyond the range
    const auto s = mapper.addFrame(i, T, dets);
    EXPECT_EQ(s.detections, static_cast<int>(dets.size()));
    EXPECT_EQ(s.lifted + static_cast<int>(s.rejected.size()), s.detections);
  }
  EXPECT_EQ(mapper.framesAdded(), 25);
  EXPECT_FALSE(mapper.rejections().empty());  // the corner box is beyond the range every time
  const auto fused = mapper.obstacles();
  ASSERT_EQ(fused.size(), truth.size());
  for (std::size_t j = 0; j < truth.size(); ++j) {
    EXPECT_EQ(fused[j].obstacle.cls, truth[j].cls);
    EXPECT_LT((fused[j].obstacle.p_W.head<2>() - truth[j].p_W.head<2>()).norm(), 0.05);
  }

  const auto obstacles = planningObstacles(fused);
  const gapf::Aabb bounds = mapBounds(obstacles, cameras, 5.0);
  EXPECT_LE(bounds.min.z(), 0.0);
  EXPECT_GE(bounds.max.z(), 28.0);
  for (const auto& o : obstacles) {
    EXPECT_TRUE(bounds.contains(o.bounds().min));
    EXPECT_TRUE(bounds.contains(o.bounds().max));
  }
  const fs::path dir = fs::path(GAPF_BINARY_DIR) / "test-mapping-octomap";
  fs::remove_all(dir);
  const fs::path bt = dir / "map.bt";
  writeObstacleMap(obstacles, bounds, bt, 0.5);
  ASSERT_TRUE(fs::exists(bt));
  for (const auto& e : fs::directory_iterator(dir))  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  const auto world = world::VoxelWorld::fromBt(bt);
  EXPECT_NEAR(world.resolution(), 0.5, 1e-12);
  for (const auto& o : obstacles) {
    const Vec3 inside = o.shape == gapf::Shape::Column ? Vec3(o.p_W + Vec3(0, 0, 0.5 * o.height)) : o.p_W;
    const auto v = world.voxelAt(inside);
    ASSERT_TRUE(v) << o.id;
    EXPECT_EQ(v->cls, o.cls);
  }
  EXPECT_FALSE(world.voxelAt(Vec3(20, 10, 20)));
}
