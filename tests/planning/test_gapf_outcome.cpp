// G-APF's outcome, honestly reported: how often the local stage (IAPF + Alg. 3 sub-goals) reaches
// the goal on its own, when the fallback along the global path fires, and the metres per stage.
// Both global stages (the literal IRRT of Alg. 2 and our potential-guided connect) are covered.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace gapf;
using namespace gapf::planning;
using namespace gapf::world;

namespace {

Scenario load(const std::string& name) { return loadScenario(std::string(GAPF_SOURCE_DIR) + "/data/scenarios/" + name + ".json"); }

double stageMetres(const PlanResult& r, Stage s) {
  for (const auto& [stage, m] : metresByStage(r.path))
    if (stage == s) return m;
  return 0.0;
}

}  // namespace

// Measured (gapf-bench, 100 seeds, fallback off, planning/README.md): 100/100 on paper-complex
// with either global stage. The threshold, N = 96 of 100, leaves room for a few seeds on another
// standard library's floating point, not for a regression of the local stage.
TEST(GapfOutcome, OnPaperComplexTheLocalStageAloneReachesTheGoal) {
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  for (const char* global : {"connect", "irrt"}) {
    GapfConfig cfg = s.planners.gapf;
    cfg.global = global;
    cfg.fallback = false;
    GapfPlanner planner(cfg);
    int reached = 0;
    const int seeds = 100;
    for (int seed = 1; seed <= seeds; ++seed) {
      PlanningProblem problem = s.problem(world);
      problem.seed = static_cast<std::uint64_t>(seed);
      const PlanResult r = planner.solve(problem, StopCondition::iterations(2'000'000));
      EXPECT_FALSE(r.stats.fallback_used);
      if (r.status == PlanStatus::Exact) {
        ++reached;
        EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok) << seed;
        EXPECT_EQ(stageMetres(r, Stage::Irrt), 0.0) << seed;  // nothing walked along the global path
      } else {
        EXPECT_EQ(r.status, PlanStatus::LocalMinimum) << seed;
      }
    }
    std::printf("[ figures  ] paper-complex, global %s, fallback off: the local stage reached the goal in %d/%d seeds\n",
                global, reached, seeds);
    EXPECT_GE(reached, 96) << global;
  }
}

TEST(GapfOutcome, TheFallbackIsReportedWithItsMetres) {
  // A local stage allowed only 10 IAPF steps fails on every seed; the fallback finishes along
  // the global path and says so.
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  GapfConfig cfg = s.planners.gapf;
  cfg.iapf.max_steps = 10;
  const PlanResult r = GapfPlanner(cfg).solve(s.problem(world), StopCondition::iterations(2'000'000));
  ASSERT_EQ(r.status, PlanStatus::Exact) << r.message;
  EXPECT_TRUE(r.stats.fallback_used);
  EXPECT_NE(r.message.find("finished along the global path"), std::string::npos) << r.message;
  EXPECT_GT(stageMetres(r, Stage::Irrt), 0.5 * r.length);
  EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok);
  const auto doc = planResultJson(r);
  EXPECT_TRUE(doc["statistics"]["fallback_used"].get<bool>());
  EXPECT_GT(doc["statistics"]["metres_by_stage"]["irrt"].get<double>(), 0.0);
  // The same without the fallback: the local stage's failure is the result.
  cfg.fallback = false;
  const PlanResult off = GapfPlanner(cfg).solve(s.problem(world), StopCondition::iterations(2'000'000));
  EXPECT_EQ(off.status, PlanStatus::LocalMinimum);
  EXPECT_FALSE(off.stats.fallback_used);
}

TEST(GapfOutcome, TheConnectStageIsAtLeastAsShortAsTheLiteralIrrtOnBothSpecWorlds) {
  // Not a timing: the mean length over 20 seeds of G-APF (post-processing on) with each global
  // stage. Measured (planning/README.md): connect 24.5 / 45.3 m, irrt 24.5 / 53.3 m.
  for (const char* name : {"paper-simple", "paper-complex"}) {
    const Scenario s = load(name);
    const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
    double mean[2] = {0.0, 0.0};
    for (int k = 0; k < 2; ++k) {
      PlannerConfigs configs = s.planners;
      configs.gapf.global = k == 0 ? "connect" : "irrt";
      auto planner = makePlanner("gapf", configs);
      for (int seed = 1; seed <= 20; ++seed) {
        PlanningProblem problem = s.problem(world);
        problem.seed = static_cast<std::uint64_t>(seed);
        const PlanResult r = planner->solve(problem, StopCondition::iterations(2'000'000));
        ASSERT_EQ(r.status, PlanStatus::Exact) << name << " seed " << seed;
        ASSERT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok) << name << " " << seed;
        mean[k] += r.length / 20.0;
      }
    }
    std::printf("[ figures  ] %s: mean G-APF length over 20 seeds, connect %.3f m, irrt %.3f m\n", name, mean[0], mean[1]);
    EXPECT_LE(mean[0], mean[1] * 1.01) << name;
  }
}

TEST(GapfOutcome, ExtraCandidatesAreSearchedOnlyAfterAQuickFirstOne) {
  // Counts, not time: with the limit at 1 iteration no first candidate qualifies, so each seed
  // keeps exactly one; without a limit some seed of paper-complex finds more (measured: 2-3).
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  std::uint64_t most[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    PlannerConfigs configs = s.planners;
    configs.gapf.connect.extra_candidates_max_iterations = k == 0 ? 1 : 0;
    auto planner = makePlanner("gapf", configs);
    for (int seed = 1; seed <= 5; ++seed) {
      PlanningProblem problem = s.problem(world);
      problem.seed = static_cast<std::uint64_t>(seed);
      const PlanResult r = planner->solve(problem, StopCondition::iterations(2'000'000));
      ASSERT_EQ(r.status, PlanStatus::Exact) << seed;
      ASSERT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok) << seed;
      most[k] = std::max(most[k], r.stats.global_candidates);
    }
  }
  EXPECT_EQ(most[0], 1u);
  EXPECT_GT(most[1], 1u);
}

TEST(GapfOutcome, TheConnectRetryAndCandidateLimitAreReadFromJson) {
  PlannerConfigs configs;
  applyPlannerJson(nlohmann::json::parse(R"({"gapf": {"connect": {"clearance_retry": true, "extra_candidates_max_iterations": 7}}})"),
                   "test.json", configs);
  EXPECT_TRUE(configs.gapf.connect.clearance_retry);
  EXPECT_EQ(configs.gapf.connect.extra_candidates_max_iterations, 7u);
  const nlohmann::json back = plannerConfigJson("gapf", configs);
  EXPECT_EQ(back["connect"]["clearance_retry"], true);
  EXPECT_EQ(back["connect"]["extra_candidates_max_iterations"], 7);
  PlannerConfigs bad;
  EXPECT_THROW(applyPlannerJson(nlohmann::json::parse(R"({"gapf": {"connect": {"clearance_retry": 1}}})"), "test.json", bad),
               std::exception);
}
