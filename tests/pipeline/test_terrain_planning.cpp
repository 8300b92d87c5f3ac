// A DEM's ground as planning obstacles (mapping/terrain_obstacles.hpp, as gapf run plans over a
// DEM): the boxes hold every ground sample, and a path planned with them keeps the safety radius
// above a ridge that a path planned against the volume's floor alone cuts through.
#include "analytic_terrain.hpp"
#include "gapf/mapping/terrain_obstacles.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace gapf;

namespace {

// A ridge along y: 12 m at x = 0, falling off over about 10 m either side; no data beyond 60 m.
std::shared_ptr<gapf::testing::AnalyticTerrain> ridgeTerrain() {
  return std::make_shared<gapf::testing::AnalyticTerrain>(
      [](double x, double y) -> std::optional<double> {
        if (std::abs(x) > 60 || std::abs(y) > 60) return std::nullopt;
        return 12.0 * std::exp(-(x / 10.0) * (x / 10.0));
      },
      0.0, 12.0);
}

const Aabb kBounds{Vec3(-40, -20, 0), Vec3(40, 20, 20)};

// The least height of the path above the ridge, sampled every 0.1 m.
double clearanceAboveGround(const mapping::Terrain& t, const std::vector<planning::Waypoint>& path) {
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec3 a = path[i].p_W, b = path[i + 1].p_W;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
      least = std::min(least, p.z() - *t.heightAt(p.x(), p.y()));
    }
  }
  return least;
}

planning::PlanResult plan(const std::vector<Obstacle>& obstacles, std::uint64_t seed) {
  const world::PrimitiveWorld world(kBounds, obstacles);
  const planning::PlanningProblem problem{&world, &world, Vec3(-30, 0, 5), Vec3(30, 0, 5), 0.3, seed};
  return planning::makePlanner("gapf")->solve(problem, planning::StopCondition::iterations(200'000));
}

}  // namespace

TEST(TerrainObstacles, BoxesHoldEveryGroundSampleAndStandOnTheFloor) {
  const auto ridge_terrain = ridgeTerrain();
  const mapping::Terrain& ridge = *ridge_terrain;
  const auto boxes = mapping::terrainObstacles(ridge, kBounds);
  ASSERT_FALSE(boxes.empty());
  EXPECT_LE(boxes.size(), mapping::TerrainObstacleConfig{}.max_cells);
  for (const Obstacle& o : boxes) {
    EXPECT_EQ(o.shape, Shape::Box);
    EXPECT_NEAR(o.p_W.z() - o.half_extents.z(), kBounds.min.z(), 1e-9) << o.id;
  }
  // Every point of the ground inside the extent (a finer grid than the boxes' own samples) lies
  // inside a box, or within the bilinear-free analytic ridge's rise between two 0.5 m samples.
  int outside = 0;
  for (double x = -40; x <= 40; x += 0.37)
    for (double y = -20; y <= 20; y += 1.3) {
      const double z = *ridge.heightAt(x, y);
      const bool held = std::any_of(boxes.begin(), boxes.end(), [&](const Obstacle& o) {
        return std::abs(x - o.p_W.x()) <= o.half_extents.x() + 1e-9 && std::abs(y - o.p_W.y()) <= o.half_extents.y() + 1e-9 &&
               z <= o.p_W.z() + o.half_extents.z() + 0.05;
      });
      if (!held && z > kBounds.min.z() + 1e-6) ++outside;
    }
  EXPECT_EQ(outside, 0);
  // Flat ground gives none.
  EXPECT_TRUE(mapping::terrainObstacles(mapping::FlatTerrain(0.0), kBounds).empty());
}

TEST(TerrainObstacles, CellsWidenToKeepWithinTheLimit) {
  const auto ridge_terrain = ridgeTerrain();
  const mapping::Terrain& ridge = *ridge_terrain;
  mapping::TerrainObstacleConfig cfg;
  cfg.max_cells = 100;
  const auto boxes = mapping::terrainObstacles(ridge, kBounds, cfg);
  EXPECT_LE(boxes.size(), 100u);
  EXPECT_GE(boxes.front().half_extents.x() * 2, std::sqrt(80.0 * 40.0 / 100.0) - 1e-9);
}

TEST(TerrainObstacles, APathKeepsTheSafetyRadiusOverARidgeThatTheFloorAloneLetsItCut) {
  const auto ridge_terrain = ridgeTerrain();
  const mapping::Terrain& ridge = *ridge_terrain;
  const auto ground = mapping::terrainObstacles(ridge, kBounds);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const planning::PlanResult with = plan(ground, seed);
    ASSERT_EQ(with.status, planning::PlanStatus::Exact) << with.message;
    EXPECT_GE(clearanceAboveGround(ridge, with.path), 0.3 - 1e-6) << "seed " << seed;
    // The same problem against the floor alone goes straight through the ridge.
    const planning::PlanResult without = plan({}, seed);
    ASSERT_EQ(without.status, planning::PlanStatus::Exact);
    EXPECT_LT(clearanceAboveGround(ridge, without.path), 0.0) << "seed " << seed;
  }
}
