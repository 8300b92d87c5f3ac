// APF-PSO and MOD-RRT* (baselines.hpp): behaviours their papers claim, against the independent
// checker and simple oracles. The planner contract suite covers them too (plannerNames()).
#include "gapf/planning/baselines.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"
#include "planning_worlds.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace gapf;
using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::planning;
using namespace gapf::world;

namespace {

using gapf::testing::loadSpecScenario;
const Aabb kBounds = gapf::testing::kOpenWorldBounds;

// The contract's open world, with a second tree above the line's middle.
std::vector<Obstacle> openWorldObstacles() {
  auto obstacles = gapf::testing::openWorldObstacles();
  obstacles.push_back({.id = "t2", .shape = Shape::Sphere, .cls = ObstacleClass::Tree, .confidence = 0.9, .p_W = Vec3(10, 10, 7), .radius = 1.5});
  return obstacles;
}

}  // namespace

TEST(ApfPso, TheSwarmsBestFitnessNeverRisesAndImproves) {
  int improved = 0;
  gapf::testing::forEachSpecWorldAndSeed(5, [&](const char* name, const Scenario& s, const PlanningProblem& problem) {
    const std::uint64_t seed = problem.seed;
    ApfPsoPlanner pso(s.planners.apf_pso);
    const PlanResult r = pso.solve(problem, StopCondition::iterations(50'000'000));
    const auto& h = pso.fitnessHistory();
    ASSERT_EQ(h.size(), static_cast<size_t>(s.planners.apf_pso.iterations) + 1);
    for (size_t i = 1; i < h.size(); ++i) EXPECT_LE(h[i], h[i - 1]);
    improved += h.back() < h.front();
    EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok);
    if (r.status == PlanStatus::Exact) {
      // The reported best path is the one the fitness describes.
      EXPECT_NEAR(h.back(), r.length + s.planners.apf_pso.smoothness_weight * turningAngleSum(r.path), 1e-9);
    }
    std::printf("[ figures  ] %s seed %llu: fitness %.2f -> %.2f, %s, length %.2f m; %s\n", name,
                static_cast<unsigned long long>(seed), h.front(), h.back(), std::string(toString(r.status)).c_str(),
                r.length, r.message.c_str());
  });
  EXPECT_GE(improved, 5);  // the swarm beats its initial best in at least half of the runs
}

TEST(ApfPso, TheTunedCoefficientsReachTheWalker) {
  // Degenerate search boxes fix the coefficients: at Table 3's values and threat scale 1 the swarm's
  // walk is plain APF's, bit for bit; a larger threat scale (earlier, wider repulsion) changes it.
  // paper-complex: APF walks into the U of C1-C13 (SPEC), so the walk is long enough to differ.
  const Scenario s = loadSpecScenario("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  ApfPsoConfig fixed = s.planners.apf_pso;
  fixed.k_att_min = fixed.k_att_max = 15.0;
  fixed.k_rep_min = fixed.k_rep_max = 10.0;
  fixed.rho_scale_min = fixed.rho_scale_max = 1.0;
  ApfPsoConfig wide = fixed;
  wide.rho_scale_min = wide.rho_scale_max = 2.5;
  const PlanResult a = ApfPsoPlanner(fixed).solve(s.problem(world), StopCondition::iterations(50'000'000));
  const PlanResult b = ApfPsoPlanner(wide).solve(s.problem(world), StopCondition::iterations(50'000'000));
  const PlanResult apf = makePlanner("apf", s.planners)->solve(s.problem(world), StopCondition::iterations(50'000'000));
  ASSERT_EQ(a.path.size(), apf.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i].p_W, apf.path[i].p_W) << i;
  bool differs = a.path.size() != b.path.size();
  for (size_t i = 0; !differs && i < a.path.size(); ++i) differs = a.path[i].p_W != b.path[i].p_W;
  EXPECT_TRUE(differs);
}

TEST(ModRrtStar, PathsAreNoLongerThanRrtsOnAverageInAnOpenWorld) {
  const auto obstacles = openWorldObstacles();
  const PrimitiveWorld world(kBounds, obstacles);
  double rrt = 0.0, mod = 0.0, mod_smooth = 0.0, rrt_smooth = 0.0;
  const int n = 20;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    const PlanningProblem problem{&world, &world, Vec3(1, 1, 1), Vec3(18, 17, 12), 0.3, seed};
    const PlanResult a = makePlanner("rrt")->solve(problem, StopCondition::iterations(2'000'000));
    const PlanResult b = makePlanner("mod_rrt_star")->solve(problem, StopCondition::iterations(2'000'000));
    ASSERT_EQ(a.status, PlanStatus::Exact);
    ASSERT_EQ(b.status, PlanStatus::Exact) << b.message;
    EXPECT_TRUE(gapf::testing::checkPath(obstacles, kBounds, b.path, 0.3).ok) << seed;
    EXPECT_EQ(b.path.back().p_W, problem.goal_W);
    rrt += a.length / n;
    mod += b.length / n;
    rrt_smooth += turningAngleSum(a.path) / n;
    mod_smooth += turningAngleSum(b.path) / n;
  }
  std::printf("[ figures  ] open world, %d seeds: mean length RRT %.2f m, MOD-RRT* %.2f m (straight %.2f m); "
              "mean turning RRT %.2f rad, MOD-RRT* %.2f rad\n",
              n, rrt, mod, (Vec3(18, 17, 12) - Vec3(1, 1, 1)).norm(), rrt_smooth, mod_smooth);
  EXPECT_LE(mod, rrt);
  EXPECT_LT(mod_smooth, rrt_smooth);
}

TEST(ModRrtStar, SolvesBothPaperWorlds) {
  gapf::testing::forEachSpecWorldAndSeed(5, [](const char* name, const Scenario& s, const PlanningProblem& problem) {
    const PlanResult r = makePlanner("mod_rrt_star", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
    ASSERT_EQ(r.status, PlanStatus::Exact) << name << " " << r.message;
    EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok);
    EXPECT_GE(r.length, (s.goal_W - s.start_W).norm() - 1e-9);
  });
}

TEST(Baselines, JsonSections) {
  PlannerConfigs c;
  applyPlannerJson(nlohmann::json::parse(R"({"apf_pso": {"particles": 4, "k_att_range": [2, 20], "apf": {"step": 0.3}},
                                             "mod_rrt_star": {"rewire_radius": 3.0, "shortcut": false, "post": {"smooth": true}}})"),
                   "planners", c);
  EXPECT_EQ(c.apf_pso.particles, 4);
  EXPECT_DOUBLE_EQ(c.apf_pso.k_att_min, 2.0);
  EXPECT_DOUBLE_EQ(c.apf_pso.k_att_max, 20.0);
  EXPECT_DOUBLE_EQ(c.apf_pso.apf.step, 0.3);
  EXPECT_DOUBLE_EQ(c.mod_rrt_star.rewire_radius, 3.0);
  EXPECT_FALSE(c.mod_rrt_star.shortcut);
  EXPECT_TRUE(c.post.mod_rrt_star.smooth);
  EXPECT_THROW(applyPlannerJson(nlohmann::json::parse(R"({"apf_pso": {"k_att_range": [20, 2]}})"), "planners", c), gapf::InputError);
  EXPECT_THROW(applyPlannerJson(nlohmann::json::parse(R"({"mod_rrt_star": {"radius": 1}})"), "planners", c), gapf::InputError);
  const auto j = plannerConfigJson("apf_pso", PlannerConfigs{});
  EXPECT_EQ(j["particles"], PlannerConfigs{}.apf_pso.particles);
}
