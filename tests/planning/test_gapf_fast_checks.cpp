// The planners' speed-ups must not change an answer: the closed-form segment decisions for columns
// and boxes (and the last-blocker hint) against dense sampling of the brute-force distance, the
// linear scan of small trees against the k-d tree, and the clearance a post-processed plan reports
// (the raw path's is skipped) against the clearance of the path it returns.
#include "gapf/planning/nearest_index.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/scenario.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "independent_checker.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

using namespace gapf;
using namespace gapf::planning;
using namespace gapf::world;

namespace {

struct Rng {
  std::mt19937_64 gen{12};
  double operator()(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
};

// Minimum brute-force distance along a-b, sampled every `ds`.
double sampledMinimum(const std::vector<Obstacle>& obstacles, const Vec3& a, const Vec3& b, double ds) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / ds)));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k) best = std::min(best, gapf::testing::bruteClearance(obstacles, a + (b - a) * (double(k) / n)));
  return best;
}

}  // namespace

TEST(GapfFastChecks, SegmentDecisionsAgreeWithDenseSampling) {
  Rng rng;
  std::vector<Obstacle> obs;
  for (int i = 0; i < 18; ++i) {
    Obstacle o;
    o.id = "o" + std::to_string(i);
    o.shape = static_cast<Shape>(i % 3);
    o.p_W = Vec3(rng(2, 18), rng(2, 18), o.shape == Shape::Column ? rng(0, 4) : rng(2, 10));
    o.radius = rng(0.3, 1.5);
    o.height = rng(2, 8);
    o.half_extents = Vec3(rng(0.3, 1.5), rng(0.3, 1.5), rng(0.3, 1.5));
    obs.push_back(o);
  }
  const Aabb bounds{Vec3(0, 0, 0), Vec3(20, 20, 14)};
  const PrimitiveWorld world(bounds, obs);
  const double radius = 0.3, ds = 2e-3;
  int hits = 0, near_misses = 0, segments = 0;
  auto check = [&](const Vec3& a, const Vec3& b) {
    if (!bounds.contains(a) || !bounds.contains(b)) return;
    ++segments;
    const bool free = world.isSegmentFree(a, b, radius);
    const double sampled = sampledMinimum(obs, a, b, ds);
    // Free: no point is within the radius, so no sample is. Blocked: some point is, and a sample
    // lies within ds/2 of it (the distance is 1-Lipschitz).
    if (free) EXPECT_GT(sampled, radius - 1e-9) << a.transpose() << " -> " << b.transpose();
    else EXPECT_LE(sampled, radius + 0.5 * ds + 1e-9) << a.transpose() << " -> " << b.transpose();
    hits += free ? 0 : 1;
    near_misses += free && sampled < radius + 0.05 ? 1 : 0;
  };
  for (int i = 0; i < 400; ++i) {
    const Vec3 a(rng(0, 20), rng(0, 20), rng(0, 14));
    const Vec3 dir = Vec3(rng(-1, 1), rng(-1, 1), i % 10 == 0 ? 0.0 : rng(-1, 1)).normalized();
    check(a, a + rng(0.05, 6.0) * dir);
  }
  // Grazing segments: tangent to a column's side, over its rim, and along a box's edge, at the
  // safety radius plus or minus a few millimetres (where the closed forms and the numeric rims meet).
  for (const Obstacle& o : obs) {
    for (const double off : {-4e-3, 4e-3}) {
      if (o.shape == Shape::Column) {
        const double r = o.radius + radius + off;
        check(o.p_W + Vec3(-3, r, 0.5 * o.height), o.p_W + Vec3(3, r, 0.5 * o.height));         // beside
        check(o.p_W + Vec3(-3, 0, o.height + radius + off), o.p_W + Vec3(3, 0.2, o.height + radius + off));  // over the top
        const double d = (o.radius + radius + off) / std::sqrt(2.0);  // over the rim, diagonally
        check(o.p_W + Vec3(o.radius + 0.2, -3, o.height + d), o.p_W + Vec3(o.radius + 0.2, 3, o.height + d));
      } else if (o.shape == Shape::Box) {
        const Vec3 e = o.half_extents;
        check(o.p_W + Vec3(-3, e.y() + radius + off, 0), o.p_W + Vec3(3, e.y() + radius + off, 0));  // a face
        const double d = (radius + off) / std::sqrt(2.0);                                          // an edge
        check(o.p_W + Vec3(-3, e.y() + d, e.z() + d), o.p_W + Vec3(3, e.y() + d, e.z() + d));
      }
    }
  }
  std::printf("[ figures  ] %d segments: %d blocked, %d free within 5 cm of the radius\n", segments, hits, near_misses);
  EXPECT_GT(hits, 50);
  EXPECT_GT(near_misses, 10);
}

TEST(GapfFastChecks, SmallTreesScanAndLargeTreesSearchTheSameNearestNode) {
  Rng rng;
  detail::NearestIndex index;
  std::vector<Vec3> points;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(rng(-50, 50), rng(-50, 50), rng(-50, 50));
    index.insert(i, p);
    points.push_back(p);
    for (int q = 0; q < 5; ++q) {
      const Vec3 x(rng(-60, 60), rng(-60, 60), rng(-60, 60));
      int best = 0;
      for (size_t k = 1; k < points.size(); ++k)
        if ((points[k] - x).squaredNorm() < (points[static_cast<size_t>(best)] - x).squaredNorm()) best = static_cast<int>(k);
      ASSERT_EQ(index.nearest(x), best) << "after " << points.size() << " points";
      std::vector<int> within, expected;
      index.within(x, 20.0, within);
      for (size_t k = 0; k < points.size(); ++k)
        if ((points[k] - x).squaredNorm() < 400.0) expected.push_back(static_cast<int>(k));
      ASSERT_EQ(within, expected) << "after " << points.size() << " points";
    }
  }
}

TEST(GapfFastChecks, APostProcessedPlanReportsTheClearanceOfThePathItReturns) {
  const Scenario s = loadScenario(std::string(GAPF_SOURCE_DIR) + "/data/scenarios/paper-complex.json");
  const PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
  PlanningProblem problem = s.problem(world);
  problem.seed = 3;
  auto processed = makePlanner("gapf", s.planners);
  const PlanResult r = processed->solve(problem, StopCondition::after(std::chrono::seconds(10)));
  ASSERT_EQ(r.status, PlanStatus::Exact) << r.message;
  EXPECT_EQ(r.min_clearance, pathClearance(world, r.path));
  EXPECT_GT(r.min_clearance, s.safety_radius);
  EXPECT_TRUE(gapf::testing::checkPath(s.obstacles, s.bounds, r.path, s.safety_radius).ok);
  // Unwrapped, the planner still reports its own (raw) path's clearance.
  GapfPlanner raw(s.planners.gapf);
  const PlanResult q = raw.solve(problem, StopCondition::after(std::chrono::seconds(10)));
  ASSERT_EQ(q.status, PlanStatus::Exact) << q.message;
  EXPECT_EQ(q.min_clearance, pathClearance(world, q.path));
  EXPECT_GT(q.min_clearance, 0.0);
}
