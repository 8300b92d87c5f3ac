// StopCondition (deadline, cancel flag, composition, overflow-free budgets) and planners at any
// scale (bounds of 1e308, 1e12 and 1e6 m): every planner returns a path that starts at
// the start, within its deadline plus a slack. Deadline tests assert the elapsed time with a
// generous slack (the CI machine is shared); nothing else here is timed.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"
#include "sealed_box.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

using namespace gapf;
using namespace gapf::planning;
using namespace gapf::world;
using Clock = std::chrono::steady_clock;
using gapf::testing::sealedBox;

namespace {

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Slack over a deadline. These tests catch a planner that ignores its stop condition (it would
// run for minutes or hang), not one a little late: on a 2-core machine shared with a training
// run the on-time solves took up to 1.46 s against a 0.3 s deadline, so the slack is wide.
constexpr double kSlack = 5.0;

Scenario load(const std::string& name) { return loadScenario(std::string(GAPF_SOURCE_DIR) + "/data/scenarios/" + name + ".json"); }

}  // namespace

TEST(StopCondition, BudgetsBeyondTheClockMeanNoDeadline) {
  // duration_cast of these to nanoseconds overflows int64 (an instant timeout).
  for (double budget : {std::numeric_limits<double>::infinity(), 1e10, 1e300}) {
    const StopCondition s = StopCondition::after(std::chrono::duration<double>(budget));
    EXPECT_FALSE(s.hasDeadline()) << budget;
    EXPECT_FALSE(s.expired()) << budget;
    EXPECT_FALSE(s.shouldStop(0)) << budget;
  }
  const StopCondition two = StopCondition::after(std::chrono::duration<double>(2.0));
  ASSERT_TRUE(two.hasDeadline());
  EXPECT_NEAR(std::chrono::duration<double>(two.deadline() - Clock::now()).count(), 2.0, 0.5);
  EXPECT_FALSE(two.expired());
}

TEST(StopCondition, ZeroNegativeAndNanBudgetsAreAlreadyExpired) {
  for (double budget : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    const StopCondition s = StopCondition::after(std::chrono::duration<double>(budget));
    EXPECT_TRUE(s.expired()) << budget;
    EXPECT_TRUE(s.shouldStop(0)) << budget;
  }
}

TEST(StopCondition, ACancelFlagStopsAndConditionsCompose) {
  std::atomic<bool> flag{false};
  const StopCondition cap = StopCondition::iterations(1000);
  const StopCondition both = cap.withCancelFlag(&flag);
  EXPECT_FALSE(both.shouldStop(0));
  EXPECT_TRUE(both.shouldStop(1000));  // the cap survives the composition
  flag = true;
  EXPECT_TRUE(both.expired());
  EXPECT_TRUE(both.shouldStop(64));   // flags are read with the clock, every 64 iterations
  EXPECT_FALSE(cap.shouldStop(64));   // the original is unchanged
  const StopCondition a = StopCondition::after(std::chrono::seconds(100));
  const StopCondition b = StopCondition::after(std::chrono::milliseconds(1));
  EXPECT_EQ((a && b).deadline(), std::min(a.deadline(), b.deadline()));
  EXPECT_EQ((a && StopCondition::iterations(7)).maxIterations(), 7u);
}

// Every planner of the factory (with its default post-processing) against the stop condition.
class StopContract : public ::testing::TestWithParam<std::string> {};

namespace {

// The sealed-goal problem in the box [0, max_W] under a 0.3 s deadline: not exact, and on time.
PlanResult solveSealedUnderADeadline(const std::string& planner, const Vec3& max_W) {
  const auto obstacles = sealedBox();
  const PrimitiveWorld world({Vec3::Zero(), max_W}, obstacles);
  const double deadline = 0.3;
  const auto t0 = Clock::now();
  PlanResult r = makePlanner(planner)->solve({&world, &world, Vec3(1, 1, 1), Vec3(10, 10, 10), 0.3, 5},
                                             StopCondition::after(std::chrono::duration<double>(deadline)));
  const double elapsed = secondsSince(t0);
  EXPECT_NE(r.status, PlanStatus::Exact);
  EXPECT_LE(elapsed, deadline + kSlack) << planner;
  std::printf("[ figures  ] %s: sealed goal, box %.0e m, deadline %.2f s, returned after %.3f s (%s)\n", planner.c_str(),
              max_W.x(), deadline, elapsed, std::string(toString(r.status)).c_str());
  return r;
}

}  // namespace

TEST_P(StopContract, HonoursADeadline) { solveSealedUnderADeadline(GetParam(), Vec3::Constant(20.0)); }

// The same at scale with no way to the goal: only the deadline ends the search.
TEST_P(StopContract, HonoursADeadlineInAHugeBox) {
  const PlanResult r = solveSealedUnderADeadline(GetParam(), Vec3(1e12, 20, 20));
  ASSERT_FALSE(r.path.empty());
  EXPECT_EQ(r.path.front().p_W, Vec3(1, 1, 1));
}

// A free straight line of 1e11 m: the guide and the straight flights are resampled with capped
// counts (no int overflow, no 1e12 waypoints), and the walk still stops at the deadline.
TEST_P(StopContract, AFarGoalAcrossAHugeBoxReturnsOnTime) {
  const PrimitiveWorld world({Vec3::Zero(), Vec3(1e12, 20, 20)}, {});
  const double deadline = 0.3;
  const auto t0 = Clock::now();
  const PlanResult r = makePlanner(GetParam())->solve({&world, &world, Vec3(1, 1, 1), Vec3(1e11, 10, 10), 0.3, 5},
                                                      StopCondition::after(std::chrono::duration<double>(deadline)));
  EXPECT_LE(secondsSince(t0), deadline + kSlack) << GetParam();
  ASSERT_FALSE(r.path.empty());
  EXPECT_EQ(r.path.front().p_W, Vec3(1, 1, 1));
  EXPECT_LE(r.path.size(), 2'000'000u) << GetParam();
  if (r.status == PlanStatus::Exact) {
    EXPECT_EQ(r.path.back().p_W, Vec3(1e11, 10, 10));
  }
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, StopContract, ::testing::ValuesIn(plannerNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(StopCondition, PostProcessingStopsWhenTheConditionHasFired) {
  // A long zig-zag: many rounds of work. With an expired condition the processing returns the
  // (resampled) input at once; it is still the same free polyline from start to goal.
  const PrimitiveWorld world({Vec3::Zero(), Vec3::Constant(20.0)}, {});
  std::vector<Waypoint> path{{Vec3(1, 1, 1), Stage::Start}};
  for (int i = 1; i < 200; ++i) path.push_back({Vec3(1 + 0.09 * i, 1 + (i % 2 ? 1.0 : 0.0), 1), Stage::Rrt});
  path.push_back({Vec3(19, 1, 1), Stage::Goal});
  PathProcessingConfig cfg = defaultGapfPathProcessing();
  const StopCondition expired = StopCondition::after(std::chrono::duration<double>(0.0));
  const auto stopped = processPath(world, path, 0.3, cfg, &expired);
  const auto full = processPath(world, path, 0.3, cfg);
  EXPECT_EQ(stopped.front().p_W, path.front().p_W);
  EXPECT_EQ(stopped.back().p_W, path.back().p_W);
  EXPECT_GT(pathLength(stopped), pathLength(full) + 1.0);  // it really did stop early
  EXPECT_NEAR(pathLength(full), 18.0, 0.01);                 // the straight line when it may finish
}

TEST(Provenance, PostProcessingKeepsTheStagesAndFlagsShortcutPoints) {
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  const PlanningProblem problem = s.problem(world);
  const PlanResult raw = GapfPlanner(s.planners.gapf).solve(problem, StopCondition::iterations(2'000'000));
  const PlanResult g = makePlanner("gapf", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
  ASSERT_EQ(g.status, PlanStatus::Exact) << g.message;
  EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, g.path, s.safety_radius).ok);
  EXPECT_EQ(g.path.front().stage, Stage::Start);
  EXPECT_EQ(g.path.back().stage, Stage::Goal);
  size_t flagged = 0;
  for (size_t i = 0; i < g.path.size(); ++i) {
    EXPECT_NE(g.path[i].stage, Stage::Shortcut) << i;  // the stage survives; the flag marks the change
    flagged += g.path[i].shortcut;
  }
  EXPECT_GT(flagged, 0u);
  EXPECT_FALSE(g.path.front().shortcut);
  EXPECT_FALSE(g.path.back().shortcut);
  // Every stage in the processed path was a stage of the raw one, and the metres add up.
  double sum = 0.0;
  for (const auto& [stage_key, m] : metresByStage(g.path)) {
    sum += m;
    const auto stage = stage_key;  // a structured binding cannot be captured before C++20 (clang)
    EXPECT_TRUE(std::any_of(raw.path.begin(), raw.path.end(), [&](const Waypoint& w) { return w.stage == stage; }))
        << toString(stage);
  }
  EXPECT_NEAR(sum, g.length, 1e-9);
  // path.json carries both.
  const auto doc = planResultJson(g);
  EXPECT_EQ(doc["waypoints"].size(), g.path.size());
  EXPECT_TRUE(doc["waypoints"][0].contains("shortcut"));
  EXPECT_TRUE(doc["statistics"].contains("metres_by_stage"));
  EXPECT_TRUE(doc["statistics"].contains("fallback_used"));
}
