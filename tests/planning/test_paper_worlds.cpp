// The SPEC's two worlds: the behaviours the paper claims, checked over seeds, and the figures
// printed for the record.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"
#include "planning_worlds.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace gapf;
using namespace gapf;  // Obstacle, Aabb, Shape (gapf/common/obstacle.hpp)
using namespace gapf::planning;
using namespace gapf::world;

namespace {

Scenario load(const std::string& name) { return gapf::testing::loadSpecScenario(name); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

TEST(PaperComplex, ApfReportsALocalMinimumInTheUTrap) {
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  const PlanResult r = makePlanner("apf", s.planners)->solve(s.problem(world), s.stop.make());
  EXPECT_EQ(r.status, PlanStatus::LocalMinimum) << r.message;
  // It stalls inside the U of C1-C13 (their footprint spans x 6-17, y 4-15).
  const Vec3 end = r.path.back().p_W;
  std::printf("[ figures  ] paper-complex APF: %s after %.2f m at (%.2f, %.2f, %.2f): %s\n",
              std::string(toString(r.status)).c_str(), r.length, end.x(), end.y(), end.z(), r.message.c_str());
  EXPECT_GT(end.x(), 6.0);
  EXPECT_LT(end.x(), 17.0);
  EXPECT_GT(end.y(), 4.0);
  EXPECT_LT(end.y(), 15.0);
  EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok);
}

TEST(PaperComplex, GapfReachesTheGoalFor100Of100Seeds) {
  const Scenario s = load("paper-complex");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  int reached = 0;
  std::vector<double> lengths, times, escapes;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    PlanningProblem problem = s.problem(world);
    problem.seed = seed;
    const PlanResult r = makePlanner("gapf", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
    const auto check = gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius);
    EXPECT_TRUE(check.ok) << "seed " << seed << ": clearance " << check.min_clearance;
    if (r.status == PlanStatus::Exact && r.path.back().p_W == s.goal_W) ++reached;
    else ADD_FAILURE() << "seed " << seed << ": " << toString(r.status) << " " << r.message;
    lengths.push_back(r.length);
    times.push_back(r.stats.total_seconds);
    escapes.push_back(static_cast<double>(r.stats.local_minimum_escapes));
  }
  std::printf("[ figures  ] paper-complex G-APF: %d/100 reached, median length %.2f m (straight line %.3f m), "
              "median time %.4f s, median escapes %.0f\n",
              reached, median(lengths), (s.goal_W - s.start_W).norm(), median(times), median(escapes));
  EXPECT_EQ(reached, 100);
}

TEST(PaperSimple, WithPhiTheUavReachesTheGoalInsideS10sThreatZone) {
  const Scenario s = load("paper-simple");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  // The goal lies inside S10's threat zone: its clearance beyond the safety radius is below rho.
  const auto s10 = std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const Obstacle& o) { return o.id == "S10"; });
  ASSERT_NE(s10, s.obstacles.end());
  const double rho = threatDistance(s10->cls, s10->confidence, s.threat);
  const double d_goal = surfaceDistance(*s10, s.goal_W).distance - s.safety_radius;
  ASSERT_LT(d_goal, rho);

  // G-APF (phi on, the default) reaches the goal itself for every seed.
  int reached = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    PlanningProblem problem = s.problem(world);
    problem.seed = seed;
    const PlanResult r = makePlanner("gapf", s.planners)->solve(problem, StopCondition::iterations(2'000'000));
    EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok) << seed;
    reached += r.status == PlanStatus::Exact && r.path.back().p_W == s.goal_W;
  }
  EXPECT_EQ(reached, 100);

  // The local stage alone, from a point inside the threat zone's neighbourhood: IAPF with phi
  // reaches the goal; report what plain APF (no phi) does from the same point.
  const Vec3 near_start(12.0, 15.0, 10.5);
  ASSERT_TRUE(world.isFree(near_start, s.safety_radius));
  const PlanningProblem local{&world, &world, near_start, s.goal_W, s.safety_radius, 1};
  const PlanResult with_phi = makePlanner("iapf", s.planners)->solve(local, StopCondition::iterations(100000));
  EXPECT_EQ(with_phi.status, PlanStatus::Exact) << with_phi.message;
  const PlanResult plain = makePlanner("apf", s.planners)->solve(local, StopCondition::iterations(100000));
  const PlanResult plain_full = makePlanner("apf", s.planners)->solve(s.problem(world), StopCondition::iterations(100000));
  std::printf("[ figures  ] paper-simple: goal %.3f m inside S10's rho %.3f m (clearance %.3f m). From (12, 15, 10.5): "
              "IAPF with phi %s (%.2f m); plain APF %s, ends %.3f m from the goal. Plain APF from the start: %s after %.2f m (%s)\n",
              rho - d_goal, rho, d_goal, std::string(toString(with_phi.status)).c_str(), with_phi.length,
              std::string(toString(plain.status)).c_str(), (plain.path.back().p_W - s.goal_W).norm(),
              std::string(toString(plain_full.status)).c_str(), plain_full.length, plain_full.message.c_str());
}

TEST(DirectionWeighting, LowersTheSumOfTurningAngles) {
  // The same IAPF with and without Eq. 13, on both SPEC worlds inside G-APF (where IAPF walks the
  // whole way), over 20 seeds each.
  double with_sum = 0.0, without_sum = 0.0;
  std::uint64_t corrections = 0;
  gapf::testing::forEachSpecWorldAndSeed(20, [&](const char*, const Scenario& s, const PlanningProblem& problem) {
    GapfConfig on = s.planners.gapf;
    GapfConfig off = on;
    off.iapf.direction_weighting = false;
    const PlanResult a = GapfPlanner(on).solve(problem, StopCondition::iterations(2'000'000));
    const PlanResult b = GapfPlanner(off).solve(problem, StopCondition::iterations(2'000'000));
    ASSERT_EQ(a.status, PlanStatus::Exact);
    ASSERT_EQ(b.status, PlanStatus::Exact);
    with_sum += gapf::testing::sumOfTurningAngles(a.path);
    without_sum += gapf::testing::sumOfTurningAngles(b.path);
    corrections += a.stats.direction_corrections;
    EXPECT_EQ(b.stats.direction_corrections, 0u);
  });
  std::printf("[ figures  ] sum of turning angles over 40 G-APF runs: with Eq. 13 %.2f rad, without %.2f rad (%llu corrections)\n",
              with_sum, without_sum, static_cast<unsigned long long>(corrections));
  EXPECT_LT(with_sum, without_sum);
  EXPECT_GT(corrections, 0u);
}
