// The ThreatField contract of world.hpp, as documented: a primitive world reports every obstacle
// within range, a voxel world at most one entry, the nearest occupied voxel (README-voxel.md).
#include "gapf/planning/potential.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/voxel_world.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::planning;
using namespace gapf::world;
using gapf::Vec3;

// Two unit cubes on the x axis, 5 m apart: the query point sees the first at 1.5 m, the second
// at 3.5 m.
const Aabb kBounds{Vec3::Zero(), Vec3::Constant(11.0)};
const Vec3 kQuery(4.5, 5.5, 5.5);
// rho = 5 m, so both cubes are within their threat distance at kQuery.
const gapf::ThreatConfig kThreat{5.0};

Obstacle cube(const char* id, double x) {
  Obstacle o;
  o.id = id;
  o.shape = Shape::Box;
  o.cls = gapf::ObstacleClass::Building;
  o.p_W = Vec3(x + 0.5, 5.5, 5.5);
  o.half_extents = Vec3::Constant(0.5);
  return o;
}

TEST(ThreatField, PrimitiveWorldReportsEveryObstacleInRange) {
  const PrimitiveWorld w(kBounds, {cube("A", 2), cube("B", 8)});
  const ThreatField& field = w;
  std::vector<NearObstacle> near;
  field.nearObstacles(kQuery, 4.0, near);
  ASSERT_EQ(near.size(), 2u);
  field.nearObstacles(kQuery, 2.0, near);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near[0].distance, 1.5, 1e-12);
}

TEST(ThreatField, VoxelWorldReportsOnlyTheNearestVoxel) {
  VoxelWorldConfig cfg;
  cfg.resolution = 1.0;
  cfg.threat = kThreat;
  const VoxelWorld w = VoxelWorld::fromVoxels({{2, 5, 5}, {8, 5, 5}}, kBounds, cfg);
  const ThreatField& field = w;
  std::vector<NearObstacle> near;
  // Both voxels are within 4 m; the contract promises the nearest one only.
  field.nearObstacles(kQuery, 4.0, near);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near[0].distance, 1.5, 1e-12);
  EXPECT_NEAR(near[0].direction.x(), 1.0, 1e-12);  // away from voxel (2, 5, 5)
  // Nearer to the second voxel, the entry is that voxel (never both).
  field.nearObstacles(Vec3(7.0, 5.5, 5.5), 4.0, near);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near[0].distance, 1.0, 1e-12);
  EXPECT_NEAR(near[0].direction.x(), -1.0, 1e-12);
  // Out of range: nothing.
  field.nearObstacles(kQuery, 1.0, near);
  EXPECT_TRUE(near.empty());
  // So the voxel world's repulsion at kQuery is that of the nearest voxel alone: the primitive
  // world with only cube A gives the same potential, the one with both cubes a larger one.
  const PrimitiveWorld only_a(kBounds, {cube("A", 2)}, kThreat);
  const PrimitiveWorld both(kBounds, {cube("A", 2), cube("B", 8)}, kThreat);
  std::vector<NearObstacle> scratch;
  const PotentialConfig pc;
  const Vec3 goal(10, 5.5, 5.5);
  const double u_voxel = totalPotential(w, kQuery, goal, 0.0, pc, scratch);
  EXPECT_NEAR(u_voxel, totalPotential(only_a, kQuery, goal, 0.0, pc, scratch), 1e-9);
  EXPECT_GT(totalPotential(both, kQuery, goal, 0.0, pc, scratch), u_voxel + 1e-6);
}

// Collision-only callers take a CollisionWorld: both worlds are one.
TEST(ThreatField, WorldsAreCollisionWorlds) {
  const PrimitiveWorld p(kBounds, {cube("A", 2)});
  const VoxelWorld v = VoxelWorld::fromVoxels({{2, 5, 5}}, kBounds, VoxelWorldConfig{});
  for (const CollisionWorld* w : {static_cast<const CollisionWorld*>(&p), static_cast<const CollisionWorld*>(&v)}) {
    EXPECT_NEAR(w->clearance(kQuery), 1.5, 1e-9);
    EXPECT_FALSE(w->isSegmentFree(Vec3(0.5, 5.5, 5.5), kQuery, 0.1));
    EXPECT_TRUE(w->isFree(kQuery, 1.0));
  }
}

}  // namespace
