// G-APF's roadmap phase (planning/README.md "The roadmap phase"): after a first route that took
// many samples, a lazy roadmap over both trees and informed free samples re-routes it. What must
// hold: it never lengthens the first route and can change its doors; a seed gives the same path;
// the stop condition still ends it with the first route; it stays off where the first route is
// quick (the SPEC worlds keep their paths).
#include "../../planning/src/potential_connect.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "planning_worlds.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

using namespace gapf;
using namespace gapf::planning;
using namespace gapf::world;

namespace {

// 40 x 20 x 4 m, split at x = 20 by a 1 m wall through the full height with two doors: a wide
// one (4 m, y in [0, 4]) far from the start-goal line y = 12 and a narrow one (1.5 m, y in
// [14, 15.5]) near it. The route through the narrow door is about 30.5 m, through the wide one
// about 34 m; the first two trees meet through either (4 of seeds 1-10 through the wide one).
const Aabb kBounds{Vec3::Zero(), Vec3(40.0, 20.0, 4.0)};
const Vec3 kStart(5.0, 12.0, 2.0), kGoal(35.0, 12.0, 2.0);

std::vector<Obstacle> wallWithTwoDoors() {
  auto wall = [](const char* id, double y0, double y1) {
    return Obstacle{.id = id, .shape = Shape::Box, .cls = ObstacleClass::Building, .confidence = 1.0,
                    .p_W = Vec3(20.0, 0.5 * (y0 + y1), 2.0), .half_extents = Vec3(0.5, 0.5 * (y1 - y0), 2.0)};
  };
  return {wall("w1", 4.0, 14.0), wall("w2", 15.5, 20.0)};
}

ConnectConfig hardWorldConfig(double roadmap_factor) {
  ConnectConfig c;
  c.candidates = 1;                // the first route alone, so that only the roadmap differs
  c.roadmap_min_iterations = 0;    // every first route counts as hard here
  c.good_enough_ratio = 1.0;       // and none is good enough to stop at
  c.roadmap_min_samples = 4000;
  c.roadmap_iterations_factor = roadmap_factor;
  return c;
}

bool pathIsFree(const World& w, const std::vector<Waypoint>& path, double radius) {
  for (size_t i = 1; i < path.size(); ++i)
    if (!w.isSegmentFree(path[i - 1].p_W, path[i].p_W, radius)) return false;
  return !path.empty();
}

}  // namespace

TEST(GapfRoadmap, NeverLengthensTheFirstRouteAndCanChangeItsDoor) {
  const PrimitiveWorld world(kBounds, wallWithTwoDoors());
  int shorter = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const PlanningProblem problem(&world, &world, kStart, kGoal, 0.3, seed);
    const detail::GlobalPath off = detail::potentialConnect(problem, hardWorldConfig(0.0), StopCondition::iterations(2'000'000));
    const detail::GlobalPath on = detail::potentialConnect(problem, hardWorldConfig(0.45), StopCondition::iterations(2'000'000));
    ASSERT_EQ(off.status, PlanStatus::Exact) << seed;
    ASSERT_EQ(on.status, PlanStatus::Exact) << seed;
    ASSERT_TRUE(pathIsFree(world, on.path, 0.3)) << seed;
    EXPECT_EQ(on.path.front().p_W, kStart);
    EXPECT_EQ(on.path.back().p_W, kGoal);
    // The same first route (same RNG up to the first connection): the roadmap holds it.
    EXPECT_LE(pathLength(on.path), pathLength(off.path) + 1e-9) << seed;
    EXPECT_GT(on.iterations, off.iterations) << seed;  // its samples are counted
    if (pathLength(on.path) < pathLength(off.path) - 1.0) ++shorter;
    std::printf("[ figures  ] seed %llu: first route %.2f m, after the roadmap %.2f m\n", static_cast<unsigned long long>(seed),
                pathLength(off.path), pathLength(on.path));
  }
  EXPECT_GE(shorter, 1);
}

TEST(GapfRoadmap, ASeedGivesTheSamePath) {
  const PrimitiveWorld world(kBounds, wallWithTwoDoors());
  const PlanningProblem problem(&world, &world, kStart, kGoal, 0.3, 7);
  const detail::GlobalPath a = detail::potentialConnect(problem, hardWorldConfig(0.45), StopCondition::iterations(2'000'000));
  const detail::GlobalPath b = detail::potentialConnect(problem, hardWorldConfig(0.45), StopCondition::iterations(2'000'000));
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i].p_W, b.path[i].p_W) << i;
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(GapfRoadmap, TheStopConditionEndsItWithTheFirstRoute) {
  const PrimitiveWorld world(kBounds, wallWithTwoDoors());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PlanningProblem problem(&world, &world, kStart, kGoal, 0.3, seed);
    const detail::GlobalPath off = detail::potentialConnect(problem, hardWorldConfig(0.0), StopCondition::iterations(2'000'000));
    ASSERT_EQ(off.status, PlanStatus::Exact);
    // A cap a few samples past the first connection: the roadmap phase starts and is cut short.
    const detail::GlobalPath cut =
        detail::potentialConnect(problem, hardWorldConfig(0.45), StopCondition::iterations(off.iterations + 10));
    ASSERT_EQ(cut.status, PlanStatus::Exact) << seed;
    ASSERT_EQ(cut.path.size(), off.path.size()) << seed;
    for (size_t i = 0; i < cut.path.size(); ++i) EXPECT_EQ(cut.path[i].p_W, off.path[i].p_W) << seed << " " << i;
    EXPECT_LE(cut.iterations, off.iterations + 10) << seed;
  }
}

TEST(GapfRoadmap, IsOffWhereTheFirstRouteIsQuick) {
  // The SPEC worlds' first routes take a few hundred samples, under roadmap_min_iterations: the
  // default and the roadmap switched off give the same paths.
  gapf::testing::forEachSpecWorldAndSeed(5, [&](const std::string& name, const Scenario& s, const PlanningProblem& problem) {
    GapfConfig cfg = s.planners.gapf;
    GapfPlanner with_default(cfg);
    cfg.connect.roadmap_iterations_factor = 0.0;
    GapfPlanner without(cfg);
    const PlanResult a = with_default.solve(problem, StopCondition::iterations(2'000'000));
    const PlanResult b = without.solve(problem, StopCondition::iterations(2'000'000));
    ASSERT_EQ(a.status, PlanStatus::Exact) << name;
    ASSERT_EQ(a.path.size(), b.path.size()) << name << " seed " << problem.seed;
    for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i].p_W, b.path[i].p_W) << name << " seed " << problem.seed;
  });
}
