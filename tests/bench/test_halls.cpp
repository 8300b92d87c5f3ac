// The halls-and-doors generator (tools/bench/src/halls.cpp) and the A* that gives every generated
// problem its optimum (voxel_grid.cpp), against brute force.
#include "bench.hpp"
#include "voxel_grid.hpp"

#include "gapf/planning/planners.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>

using namespace gapf;
using namespace gapf::bench;

namespace {

// A small map of the same kind: two storeys of halls, fast enough for brute force.
HallsConfig smallHalls() {
  HallsConfig c;
  c.size = Eigen::Vector3i(48, 40, 16);
  c.storey_height = 8;
  c.min_hall = 10;
  c.max_hall = 24;
  c.corridor_width = 2;
  c.corridor_height = 4;
  c.door_width = 2;
  c.door_height = 3;
  c.pillar_spacing = 5;
  c.shafts_per_slab = 2;
  c.shaft_min = 2;
  c.shaft_max = 4;
  return c;
}

// Every free voxel, 6-connected, from the first free one; returns how many were reached.
std::size_t floodFill(const VoxelGrid& g) {
  std::vector<std::uint8_t> seen(g.blocked.size(), 0);
  std::deque<Eigen::Vector3i> open;
  for (int z = 0; z < g.size.z() && open.empty(); ++z)
    for (int y = 0; y < g.size.y() && open.empty(); ++y)
      for (int x = 0; x < g.size.x() && open.empty(); ++x)
        if (!g.isBlocked(x, y, z)) open.push_back({x, y, z});
  if (open.empty()) return 0;
  seen[g.at(open.front().x(), open.front().y(), open.front().z())] = 1;
  std::size_t reached = 0;
  const int steps[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!open.empty()) {
    const Eigen::Vector3i v = open.front();
    open.pop_front();
    ++reached;
    for (const auto& s : steps) {
      const Eigen::Vector3i n(v.x() + s[0], v.y() + s[1], v.z() + s[2]);
      if (g.isBlocked(n.x(), n.y(), n.z()) || seen[g.at(n.x(), n.y(), n.z())]) continue;
      seen[g.at(n.x(), n.y(), n.z())] = 1;
      open.push_back(n);
    }
  }
  return reached;
}

std::size_t freeCount(const VoxelGrid& g) {
  std::size_t n = 0;
  for (auto b : g.blocked) n += b == 0;
  return n;
}

// Brute force, independent of the A*: Bellman-Ford sweeps over every voxel until no distance
// changes. A move by (dx, dy, dz) in {-1, 0, 1}^3 is allowed when every voxel of the box between
// the two voxels is free (Moving AI's rule) and costs its Euclidean length.
std::vector<double> bruteDistances(const VoxelGrid& g, const Eigen::Vector3i& s) {
  std::vector<double> d(g.blocked.size(), std::numeric_limits<double>::infinity());
  d[g.at(s.x(), s.y(), s.z())] = 0.0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int z = 0; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x) {
          if (g.isBlocked(x, y, z)) continue;
          double& here = d[g.at(x, y, z)];
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int px = x + dx, py = y + dy, pz = z + dz;
                if ((dx == 0 && dy == 0 && dz == 0) || g.isBlocked(px, py, pz)) continue;
                bool box_free = true;
                for (int bz = std::min(z, pz); bz <= std::max(z, pz); ++bz)
                  for (int by = std::min(y, py); by <= std::max(y, py); ++by)
                    for (int bx = std::min(x, px); bx <= std::max(x, px); ++bx) box_free = box_free && !g.isBlocked(bx, by, bz);
                if (!box_free) continue;
                const double via = d[g.at(px, py, pz)] + std::sqrt(double(dx * dx + dy * dy + dz * dz));
                if (via < here - 1e-12) {
                  here = via;
                  changed = true;
                }
              }
        }
  }
  return d;
}

}  // namespace

TEST(Halls, SameSeedGivesTheSameMapByteForByte) {
  const std::string a = makeHallsGrid(1).toMovingAiText();
  EXPECT_EQ(a, makeHallsGrid(1).toMovingAiText());
  EXPECT_NE(a, makeHallsGrid(2).toMovingAiText());
  EXPECT_EQ(a.rfind("voxel 200 200 36\n", 0), 0u);
  EXPECT_EQ(makeHallsGrid(5, smallHalls()).blocked, makeHallsGrid(5, smallHalls()).blocked);
}

TEST(Halls, HasStoreysHallsPillarsAndShafts) {
  const HallsConfig cfg;
  const VoxelGrid g = makeHallsGrid(1, cfg);
  // Each floor slab is blocked but for its shafts, which cover a few percent of it.
  for (int k = 1; k * cfg.storey_height < cfg.size.z(); ++k) {
    std::size_t holes = 0;
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) holes += !g.isBlocked(x, y, k * cfg.storey_height);
    EXPECT_GE(holes, static_cast<std::size_t>(cfg.shaft_min * cfg.shaft_min)) << "slab " << k;
    EXPECT_LE(holes, static_cast<std::size_t>(cfg.shafts_per_slab * cfg.shaft_max * cfg.shaft_max)) << "slab " << k;
  }
  // Mostly open (halls), but walls, pillars, slabs and corridor ceilings take a real share.
  const double free_fraction = double(freeCount(g)) / double(g.blocked.size());
  EXPECT_GT(free_fraction, 0.6);
  EXPECT_LT(free_fraction, 0.97);
}

TEST(Halls, EveryFreeVoxelIsReachable) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const VoxelGrid g = makeHallsGrid(seed);
    EXPECT_EQ(floodFill(g), freeCount(g)) << "seed " << seed;
  }
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const VoxelGrid g = makeHallsGrid(seed, smallHalls());
    EXPECT_EQ(floodFill(g), freeCount(g)) << "small, seed " << seed;
  }
}

TEST(VoxelAStar, KnownOptimaOnAnEmptyGrid) {
  const VoxelGrid g(Eigen::Vector3i(6, 6, 6));
  EXPECT_NEAR(astarLength(g, {0, 0, 0}, {5, 5, 5}), 5 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(astarLength(g, {0, 0, 0}, {5, 2, 0}), 2 * std::sqrt(2.0) + 3, 1e-12);
  EXPECT_NEAR(astarLength(g, {1, 4, 2}, {1, 4, 2}), 0.0, 1e-12);
}

TEST(VoxelAStar, AWallWithOneDoor) {
  // A wall at x = 3 with one open voxel, the door, at (3, 0, 0); one layer, so no move leaves z = 0.
  VoxelGrid g(Eigen::Vector3i(7, 5, 1));
  for (int y = 1; y < 5; ++y) g.set(3, y, 0, true);
  const double brute = bruteDistances(g, {0, 4, 0})[g.at(6, 4, 0)];
  // By hand: without corner cutting the door is entered and left along x, (2,0) -> (3,0) -> (4,0),
  // and (2,0) and (4,0) are 2 diagonal and 2 straight steps from (0,4) and (6,4): 2 (2 sqrt 2 + 2) + 2.
  EXPECT_NEAR(brute, 2 * (2 * std::sqrt(2.0) + 2) + 2, 1e-12);
  EXPECT_NEAR(astarLength(g, {0, 4, 0}, {6, 4, 0}), brute, 1e-12);
  g.set(3, 0, 0, true);  // door shut
  EXPECT_EQ(astarLength(g, {0, 4, 0}, {6, 4, 0}), -1.0);
  EXPECT_EQ(astarLength(g, {3, 2, 0}, {6, 4, 0}), -1.0);  // a blocked end
}

TEST(VoxelAStar, MatchesBruteForceOnASmallHallsMap) {
  const VoxelGrid g = makeHallsGrid(3, smallHalls());
  const std::vector<VoxelProblem> problems = pickVoxelProblems(g, 4, 3);
  ASSERT_EQ(problems.size(), 4u);
  for (const VoxelProblem& p : problems) {
    const std::vector<double> brute = bruteDistances(g, p.start);
    EXPECT_NEAR(p.optimal, brute[g.at(p.goal.x(), p.goal.y(), p.goal.z())], 1e-9);
    // And to a few other voxels, reachable or not.
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3i t((7 * k + p.goal.x()) % g.size.x(), (11 * k + p.goal.y()) % g.size.y(), (3 * k + p.goal.z()) % g.size.z());
      const double b = brute[g.at(t.x(), t.y(), t.z())];
      const double a = astarLength(g, p.start, t);
      if (std::isinf(b)) {
        EXPECT_EQ(a, -1.0);
      } else {
        EXPECT_NEAR(a, b, 1e-9);
      }
    }
  }
}

// The planner contract on a small halls map (tests/planning's suite runs on primitive worlds):
// every planner returns a path from the start that the bench's independent voxel check accepts,
// and G-APF, RRT and IRRT reach the goal, G-APF within 1.5x of the grid optimum.
class HallsPlanners : public ::testing::TestWithParam<std::string> {};

TEST_P(HallsPlanners, ReturnsCollisionFreePathsOnASmallHallsMap) {
  const VoxelGrid g = makeHallsGrid(4, smallHalls());
  const std::vector<BenchScenario> scenarios = makeVoxelGridScenarios(g, "small-halls", 2, 4);
  ASSERT_EQ(scenarios.size(), 2u);
  for (const BenchScenario& s : scenarios) {
    const planning::PlanningProblem problem{s.world.get(), s.world.get(), s.start_W, s.goal_W, s.safety_radius, 1};
    const planning::PlanResult r = planning::makePlanner(GetParam(), s.configs)->solve(problem, planning::StopCondition::iterations(300000));
    ASSERT_FALSE(r.path.empty()) << s.name;
    EXPECT_TRUE(r.path.front().p_W.isApprox(s.start_W)) << s.name;
    const PathCheck check = checkPath(s, r.path);
    EXPECT_TRUE(check.ok) << s.name << ": clearance " << check.min_clearance;
    const std::string p = GetParam();
    if (p == "gapf" || p == "rrt" || p == "irrt") {
      ASSERT_EQ(r.status, planning::PlanStatus::Exact) << s.name << ": " << r.message;
      EXPECT_TRUE(r.path.back().p_W.isApprox(s.goal_W)) << s.name;
      EXPECT_GE(r.length, (s.goal_W - s.start_W).norm() - 1e-9);
      if (p == "gapf") {
        EXPECT_LE(r.length, 1.5 * s.optimal_length) << s.name;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, HallsPlanners, ::testing::ValuesIn(planning::plannerNames()),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });
