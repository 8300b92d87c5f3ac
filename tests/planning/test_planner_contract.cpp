// The contract every planner passes (instantiated for each name of the factory).
#include "gapf/common/input_error.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"
#include "planning_worlds.hpp"
#include "sealed_box.hpp"

#include <gtest/gtest.h>

#include <chrono>

using namespace gapf;
using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::planning;
using namespace gapf::world;

namespace {

const Aabb kBounds = gapf::testing::kOpenWorldBounds;
using gapf::testing::openWorldObstacles;

class PlannerContract : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Planner> planner() const { return makePlanner(GetParam()); }
  static void expectCollisionFree(const std::vector<Obstacle>& obstacles, const PlanResult& r, double radius) {
    const auto check = gapf::testing::checkPath(obstacles, kBounds, r.path, radius);
    EXPECT_TRUE(check.ok) << "min clearance " << check.min_clearance << " in bounds " << check.in_bounds;
  }
};

}  // namespace

TEST_P(PlannerContract, SolvesAnOpenWorld) {
  const auto obstacles = openWorldObstacles();
  const PrimitiveWorld world(kBounds, obstacles);
  const PlanningProblem problem{&world, &world, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 7};
  const PlanResult r = planner()->solve(problem, StopCondition::iterations(500000));
  ASSERT_EQ(r.status, PlanStatus::Exact) << r.message;
  EXPECT_TRUE(r.path.front().p_W.isApprox(problem.start_W));
  EXPECT_TRUE(r.path.back().p_W.isApprox(problem.goal_W));
  EXPECT_GE(r.length, (problem.goal_W - problem.start_W).norm() - 1e-9);
  EXPECT_NEAR(r.length, pathLength(r.path), 1e-9);
  EXPECT_GE(r.min_clearance, 0.3);
  expectCollisionFree(obstacles, r, 0.3);
}

TEST_P(PlannerContract, ReportsInvalidStart) {
  const auto obstacles = openWorldObstacles();
  const PrimitiveWorld world(kBounds, obstacles);
  const Vec3 goal(18, 17, 12);
  EXPECT_EQ(planner()->solve({&world, &world, Vec3(6, 9, 4), goal, 0.3, 1}, StopCondition::iterations(1000)).status,
            PlanStatus::InvalidStart);  // inside the tree
  EXPECT_EQ(planner()->solve({&world, &world, Vec3(6, 9, 5.4), goal, 0.3, 1}, StopCondition::iterations(1000)).status,
            PlanStatus::InvalidStart);  // within the safety radius of its surface
  EXPECT_EQ(planner()->solve({&world, &world, Vec3(-1, 1, 1), goal, 0.3, 1}, StopCondition::iterations(1000)).status,
            PlanStatus::InvalidStart);  // out of bounds
}

TEST_P(PlannerContract, ReportsInvalidGoal) {
  const auto obstacles = openWorldObstacles();
  const PrimitiveWorld world(kBounds, obstacles);
  const Vec3 start(1, 1, 1);
  EXPECT_EQ(planner()->solve({&world, &world, start, Vec3(12, 7, 3), 0.3, 1}, StopCondition::iterations(1000)).status,
            PlanStatus::InvalidGoal);  // inside the pole
  EXPECT_EQ(planner()->solve({&world, &world, start, Vec3(10, 10, 25), 0.3, 1}, StopCondition::iterations(1000)).status,
            PlanStatus::InvalidGoal);  // out of bounds
}

TEST_P(PlannerContract, ReturnsUnderTheStopConditionWhenTheGoalIsSealedOff) {
  const auto obstacles = gapf::testing::sealedBox();
  const PrimitiveWorld world(kBounds, obstacles);
  const PlanningProblem problem{&world, &world, Vec3(1, 1, 1), Vec3(10, 10, 10), 0.3, 3};
  const std::uint64_t cap = 20000;
  const PlanResult r = planner()->solve(problem, StopCondition::iterations(cap));
  EXPECT_NE(r.status, PlanStatus::Exact);
  EXPECT_TRUE(r.status == PlanStatus::Timeout || r.status == PlanStatus::LocalMinimum || r.status == PlanStatus::Infeasible)
      << toString(r.status);
  EXPECT_LE(r.stats.iterations, cap);
  ASSERT_FALSE(r.path.empty());  // the best partial path
  EXPECT_TRUE(r.path.front().p_W.isApprox(problem.start_W));
  expectCollisionFree(obstacles, r, 0.3);
}

TEST_P(PlannerContract, SameSeedGivesTheIdenticalPath) {
  const auto obstacles = openWorldObstacles();
  const PrimitiveWorld world(kBounds, obstacles);
  const PlanningProblem problem{&world, &world, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 42};
  const PlanResult a = planner()->solve(problem, StopCondition::iterations(500000));
  const PlanResult b = makePlanner(GetParam())->solve(problem, StopCondition::iterations(500000));
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].p_W, b.path[i].p_W) << i;  // bit for bit
    EXPECT_EQ(a.path[i].stage, b.path[i].stage) << i;
  }
}

TEST_P(PlannerContract, HonoursADeadline) {
  const auto obstacles = gapf::testing::sealedBox();
  const PrimitiveWorld world(kBounds, obstacles);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planner()->solve({&world, &world, Vec3(1, 1, 1), Vec3(10, 10, 10), 0.3, 5},
                                        StopCondition::after(std::chrono::milliseconds(200)));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.status, PlanStatus::Exact);
  // The deadline plus a generous slack for a loaded CI machine (the clock is read every 64
  // iterations, and post-processing finishes its current round).
  EXPECT_LE(elapsed, 0.2 + 1.0) << GetParam();
}

namespace {
void expectSameResult(const PlanResult& a, const PlanResult& b) {
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].p_W, b.path[i].p_W) << "waypoint " << i;
    EXPECT_EQ(a.path[i].stage, b.path[i].stage) << "waypoint " << i;
  }
  EXPECT_EQ(a.min_clearance, b.min_clearance);
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
}
}  // namespace

// One World passed as both interfaces is planned on directly (PlanningProblem::world); the same
// World behind two separate interface pointers goes through the forwarding layer. Same answers.
TEST_P(PlannerContract, SeparateInterfacesPlanAsTheOneWorld) {
  const PrimitiveWorld world(kBounds, openWorldObstacles());
  const PlanningProblem one{&world, &world, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 7};
  const PlanningProblem two{static_cast<const CollisionWorld*>(&world), static_cast<const ThreatField*>(&world),
                            Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 7};
  ASSERT_EQ(one.world, static_cast<const World*>(&world));
  ASSERT_EQ(two.world, nullptr);
  expectSameResult(planner()->solve(one, StopCondition::iterations(500000)),
                   planner()->solve(two, StopCondition::iterations(500000)));
}

// PlanningProblem::world is a shortcut only while it is the problem's two interfaces: a problem
// whose interfaces were reassigned afterwards is planned on them, not on the stale World.
TEST_P(PlannerContract, StaleWorldIsIgnored) {
  const PrimitiveWorld empty(kBounds, std::vector<Obstacle>{});
  const PrimitiveWorld world(kBounds, openWorldObstacles());
  PlanningProblem stale{&empty, &empty, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 7};
  stale.collision = &world;
  stale.threats = &world;
  const PlanningProblem fresh{&world, &world, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, 7};
  expectSameResult(planner()->solve(stale, StopCondition::iterations(500000)),
                   planner()->solve(fresh, StopCondition::iterations(500000)));
}

TEST_P(PlannerContract, MisuseThrows) {
  EXPECT_THROW(planner()->solve({nullptr, nullptr, Vec3::Zero(), Vec3::Ones(), 0.3, 1}, StopCondition::iterations(10)),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, PlannerContract, ::testing::ValuesIn(plannerNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(PlannerFactory, UnknownNameListsTheKnownOnes) {
  try {
    makePlanner("astar");
    FAIL();
  } catch (const gapf::InputError& e) {  // a misuse at the factory: exit 2 in the CLI
    EXPECT_NE(std::string(e.what()).find("gapf"), std::string::npos);
  }
}
