// Path post-processing (path_processing.hpp): oracles from geometry, collisions from the
// independent checker, never from the world the path was processed in.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"
#include "planning_worlds.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace gapf;
using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::planning;
using namespace gapf::world;

namespace {

const Aabb kBounds{Vec3::Zero(), Vec3::Constant(20.0)};

std::vector<Waypoint> polyline(const std::vector<Vec3>& points) {
  std::vector<Waypoint> path;
  for (const Vec3& p : points) path.push_back({p, Stage::Rrt});
  path.front().stage = Stage::Start;
  path.back().stage = Stage::Goal;
  return path;
}

double maxTurningAngle(const std::vector<Waypoint>& path) {
  double worst = 0.0;
  for (size_t i = 2; i < path.size(); ++i) {
    const Vec3 a = path[i - 1].p_W - path[i - 2].p_W, b = path[i].p_W - path[i - 1].p_W;
    worst = std::max(worst, std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)));
  }
  return worst;
}

Scenario load(const std::string& name) { return gapf::testing::loadSpecScenario(name); }

PathProcessingConfig both() {
  PathProcessingConfig c;
  c.shortcut = true;
  c.smooth = true;
  return c;
}

}  // namespace

TEST(Shortcut, AZigZagInAnEmptyWorldBecomesTheStraightLine) {
  const PrimitiveWorld world(kBounds, {});
  std::vector<Vec3> points;
  for (int i = 0; i <= 10; ++i) points.push_back(Vec3(1.0 + 1.5 * i, 5.0 + (i % 2 ? 3.0 : 0.0), 5.0 + (i % 3)));
  points.back() = Vec3(16.0, 5.0, 5.0);
  PathProcessingConfig cfg;
  cfg.shortcut = true;
  const auto out = shortcutPath(world, polyline(points), 0.3, cfg);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.front().p_W, points.front());
  EXPECT_EQ(out.back().p_W, points.back());
  EXPECT_EQ(out.front().stage, Stage::Start);
  EXPECT_EQ(out.back().stage, Stage::Goal);
  EXPECT_NEAR(pathLength(out), (points.back() - points.front()).norm(), 1e-12);
}

TEST(Shortcut, ADetourAroundASphereBecomesNearlyTaut) {
  // A wide detour around a sphere: the shortest path with clearance r + 0.3 wraps the sphere and
  // its length has a closed form (two tangents and an arc).
  const Obstacle o{.id = "t", .shape = Shape::Sphere, .cls = ObstacleClass::Tree, .confidence = 1.0, .p_W = Vec3(10, 10, 10), .radius = 2.0};
  const PrimitiveWorld world(kBounds, {o});
  const Vec3 a(2, 10, 10), b(18, 10, 10);
  const auto detour = polyline({a, Vec3(4, 16, 10), Vec3(10, 17, 10), Vec3(16, 16, 10), b});
  ASSERT_TRUE(gapf::testing::checkPath({o}, kBounds, detour, 0.3).ok);
  PathProcessingConfig cfg;
  cfg.shortcut = true;
  const auto out = shortcutPath(world, detour, 0.3, cfg);
  const double R = 2.3, d = 8.0;                     // inflated radius, centre-to-endpoint distance
  const double tangent = std::sqrt(d * d - R * R);   // each tangent segment
  const double arc = R * (M_PI - 2.0 * std::acos(R / d));
  const double optimal = 2.0 * tangent + arc;
  const auto check = gapf::testing::checkPath({o}, kBounds, out, 0.3);
  EXPECT_TRUE(check.ok) << check.min_clearance;
  EXPECT_LT(pathLength(out), pathLength(detour));
  EXPECT_GE(pathLength(out), optimal - 1e-6);  // nothing beats the geometric optimum
  EXPECT_LT(pathLength(out), optimal * 1.01) << "optimal " << optimal;
  std::printf("[ figures  ] detour %.3f m -> shortcut %.3f m (optimum %.3f m), clearance %.4f m\n", pathLength(detour),
              pathLength(out), optimal, check.min_clearance);
}

TEST(Smooth, CutsCornersWithRoomAndShortensThePath) {
  const PrimitiveWorld world(kBounds, {});
  const auto corner = polyline({Vec3(2, 2, 5), Vec3(12, 2, 5), Vec3(12, 12, 5)});
  const auto out = smoothPath(world, corner, 0.3, both());
  EXPECT_GT(out.size(), corner.size());
  EXPECT_LT(pathLength(out), pathLength(corner));
  EXPECT_LT(maxTurningAngle(out), 0.5 * M_PI / 2.0);  // a right angle spread over several corners
  EXPECT_EQ(out.front().p_W, corner.front().p_W);
  EXPECT_EQ(out.back().p_W, corner.back().p_W);
}

TEST(Smooth, NeverCutsACornerIntoTheSafetyRadius) {
  // A corner wrapped around a column at just over the safety radius: cutting it would breach.
  const Obstacle col{.id = "c", .shape = Shape::Column, .cls = ObstacleClass::Pole, .confidence = 1.0, .p_W = Vec3(10, 10, 0), .radius = 1.0, .height = 20};
  const PrimitiveWorld world(kBounds, {col});
  const double r = 1.0 + 0.3 + 0.01;
  const auto around = polyline({Vec3(2, 10 - r, 5), Vec3(10 + r, 10 - r, 5), Vec3(10 + r, 18, 5)});
  ASSERT_TRUE(gapf::testing::checkPath({col}, kBounds, around, 0.3).ok);
  const auto out = smoothPath(world, around, 0.3, both());
  const auto check = gapf::testing::checkPath({col}, kBounds, out, 0.3);
  EXPECT_TRUE(check.ok) << check.min_clearance;
  EXPECT_LE(pathLength(out), pathLength(around) + 1e-12);
}

TEST(PathProcessing, KeepsTheClearanceOnRrtPathsInThePaperWorlds) {
  for (const char* name : {"paper-simple", "paper-complex"}) {
    const Scenario s = load(name);
    const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
    double before = 0.0, after = 0.0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      PlanningProblem problem = s.problem(world);
      problem.seed = seed;
      const PlanResult r = makePlanner("rrt", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
      ASSERT_EQ(r.status, PlanStatus::Exact);
      const auto out = processPath(world, r.path, s.safety_radius, both());
      const auto check = gapf::testing::checkPath(s.obstacles, s.bounds, out, s.safety_radius);
      EXPECT_TRUE(check.ok) << name << " seed " << seed << ": clearance " << check.min_clearance;
      EXPECT_EQ(out.front().p_W, s.start_W);
      EXPECT_EQ(out.back().p_W, s.goal_W);
      EXPECT_LT(pathLength(out), r.length);
      EXPECT_GE(pathLength(out), (s.goal_W - s.start_W).norm() - 1e-9);
      before += r.length;
      after += pathLength(out);
    }
    std::printf("[ figures  ] %s: RRT mean length %.2f m -> processed %.2f m (straight line %.3f m)\n", name,
                before / 10, after / 10, (s.goal_W - s.start_W).norm());
  }
}

TEST(PathProcessing, TheFactoryWrapsOnlyPlannersWithProcessingEnabled) {
  const Scenario s = load("paper-simple");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  const PlanningProblem problem = s.problem(world);
  // G-APF: on by default; the stage time is recorded and new waypoints are marked.
  const PlanResult g = makePlanner("gapf", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
  ASSERT_EQ(g.status, PlanStatus::Exact);
  const PlanResult raw = GapfPlanner(s.planners.gapf).solve(problem, StopCondition::iterations(2'000'000));
  EXPECT_LT(g.length, raw.length);
  EXPECT_EQ(g.stats.stage_times.back().stage, "post");
  EXPECT_GE(g.stats.total_seconds, g.stats.stage_times.back().seconds);
  EXPECT_TRUE(std::any_of(g.path.begin(), g.path.end(), [](const Waypoint& w) { return w.shortcut; }));
  EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, g.path, s.safety_radius).ok);
  // RRT: off by default, so the factory's planner is the bare one, bit for bit.
  const PlanResult r = makePlanner("rrt", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
  const PlanResult bare = RrtPlanner("rrt", s.planners.rrt).solve(problem, StopCondition::iterations(2'000'000));
  ASSERT_EQ(r.path.size(), bare.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(r.path[i].p_W, bare.path[i].p_W);
  // Turned on through the configuration, RRT's path gets shorter.
  PlannerConfigs configs = s.planners;
  configs.post.rrt.shortcut = true;
  EXPECT_LT(makePlanner("rrt", configs)->solve(problem, StopCondition::iterations(2'000'000)).length, r.length);
}

TEST(PathProcessing, JsonSectionsAndUnknownKeys) {
  PlannerConfigs c;
  applyPlannerJson(nlohmann::json::parse(R"({"rrt": {"step": 0.5, "post": {"shortcut": true, "relax_iterations": 5}},
                                             "gapf": {"post": {"smooth": false}}})"),
                   "planners", c);
  EXPECT_TRUE(c.post.rrt.shortcut);
  EXPECT_EQ(c.post.rrt.relax_iterations, 5);
  EXPECT_DOUBLE_EQ(c.rrt.step, 0.5);
  EXPECT_TRUE(c.post.gapf.shortcut);
  EXPECT_FALSE(c.post.gapf.smooth);
  EXPECT_THROW(applyPlannerJson(nlohmann::json::parse(R"({"rrt": {"post": {"shortcutt": true}}})"), "planners", c), gapf::InputError);
  EXPECT_THROW(applyPlannerJson(nlohmann::json::parse(R"({"gapf": {"iapf": {"post": {}}}})"), "planners", c), gapf::InputError);
  EXPECT_EQ(plannerConfigJson("gapf", PlannerConfigs{})["post"]["shortcut"], true);
  EXPECT_EQ(plannerConfigJson("apf", PlannerConfigs{})["post"]["shortcut"], false);
}
