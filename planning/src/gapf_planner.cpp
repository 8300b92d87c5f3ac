#include "apf_stepper.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"
#include "potential_connect.hpp"
#include "subgoal_guide.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace gapf::planning {
namespace {

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

GapfPlanner::GapfPlanner(const GapfConfig& cfg) : cfg_(cfg) {
  validateParams(cfg_, "gapf");  // the ranges declared in params.cpp
}

PlanResult GapfPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto invalid = detail::checkProblem(problem)) return *invalid;
  const detail::ProblemWorld world(problem);
  const double radius = problem.safety_radius;

  // Stage 1: the global path: potential-guided RRT-Connect (ours, the default) or IRRT (Alg. 2).
  PlanResult global;
  if (cfg_.global == "connect") {
    detail::GlobalPath g = detail::potentialConnect(problem, cfg_.connect, stop);
    global.status = g.status;
    global.path = std::move(g.path);
    global.tree = std::move(g.tree);
    global.message = std::move(g.message);
    global.stats.iterations = g.iterations;
    global.stats.rejected_samples = g.rejected;
    global.stats.global_candidates = g.candidates;
  } else {
    RrtPlanner irrt("irrt", cfg_.irrt);
    global = irrt.solve(problem, stop);
    global.stats.global_candidates = global.status == PlanStatus::Exact ? 1 : 0;
  }
  const auto t1 = std::chrono::steady_clock::now();
  PlanResult result;
  result.tree = std::move(global.tree);
  result.stats.rejected_samples = global.stats.rejected_samples;
  result.stats.global_candidates = global.stats.global_candidates;
  result.stats.stage_times.push_back({cfg_.global, seconds(t0, t1)});
  if (global.status != PlanStatus::Exact) {
    // Without a global path there are no sub-goals: report the global stage's failure.
    result.status = global.status;
    result.path = std::move(global.path);
    result.message = "global stage (" + cfg_.global + "): " + global.message;
    result.stats.iterations = global.stats.iterations;
    result.stats.total_seconds = seconds(t0, t1);
    detail::finishResult(world, result);
    return result;
  }

  // Stage 2: IAPF with sub-goals from the global path (Alg. 3).
  // The global path resampled at <= subgoal_spacing, so that sub-goals are dense along it.
  const detail::SubgoalGuide guide_index(global.path, cfg_.subgoal_spacing);
  const std::vector<Vec3>& guide = guide_index.points();
  const int last = guide_index.last();
  detail::ApfStepper walker(world, cfg_.iapf, radius, problem.start_W);
  int progress = 0;       // furthest guide index reached so far
  int subgoal = -1;       // active sub-goal index, -1 = heading for the final goal

  // Nearest guide point ahead of `progress` that X sees along a free segment (the first such
  // index among equally near ones); -1 if none. The points are tried nearest first, so the first
  // free segment decides and the farther points need no segment check.
  std::vector<std::pair<double, int>> by_distance;
  auto visibleAhead = [&](const Vec3& x) {
    by_distance.clear();
    for (int j = progress + 1; j <= last; ++j) {
      const double d = (guide[static_cast<size_t>(j)] - x).norm();
      if (d < std::numeric_limits<double>::infinity()) by_distance.push_back({d, j});
    }
    // A min-heap on (distance, index): only as many points are ordered as are tried.
    const auto farther = [](const std::pair<double, int>& a, const std::pair<double, int>& b) { return a > b; };
    std::make_heap(by_distance.begin(), by_distance.end(), farther);
    while (!by_distance.empty()) {
      std::pop_heap(by_distance.begin(), by_distance.end(), farther);
      const int j = by_distance.back().second;
      by_distance.pop_back();
      if (world.isSegmentFree(x, guide[static_cast<size_t>(j)], radius)) return j;
    }
    return -1;
  };
  // Ours: when even the sub-goal attraction stalls, fly straight to a visible guide point,
  // cutting the walk back to the last point that sees one if needed. The walked path and the
  // guide are both free and the start sees guide[1], so this always succeeds, and progress grows
  // with every escape: G-APF finishes whenever IRRT found a path.
  auto escapeAlongGuide = [&]() {
    auto& path = walker.path();
    for (size_t n = path.size(); n >= 1; --n) {
      const int j = visibleAhead(path[n - 1].p_W);
      if (j < 0) continue;
      walker.truncate(n);
      walker.walkStraight(guide[static_cast<size_t>(j)], Stage::SubGoal);
      progress = j;
      return true;
    }
    return false;
  };

  // The final goal's line of sight, tested at every step in sub-goal mode. A blocked line
  // certifies itself for a while (CollisionWorld::segmentBlocker): every segment x'-goal with
  // |x' - x| < the blocker's margin is blocked too, so those steps need no check; the answers
  // are the exact check's.
  Vec3 blocked_at = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  double blocked_within = 0.0;
  auto goalInSight = [&](const Vec3& x) {
    if ((x - blocked_at).norm() < blocked_within) return false;
    const world::SegmentBlock block = world.segmentBlocker(x, problem.goal_W, radius);
    if (!block.blocked) return true;
    blocked_at = x;
    blocked_within = block.stays_blocked_within;
    return false;
  };

  result.status = PlanStatus::LocalMinimum;
  std::uint64_t iteration = global.stats.iterations;
  std::uint64_t steps = 0;
  for (;; ++iteration, ++steps) {
    if (stop.shouldStop(iteration)) {
      result.status = PlanStatus::Timeout;
      result.message = "stop condition reached during the local stage";
      break;
    }
    if (steps >= cfg_.iapf.max_steps) {
      result.message = "local stage step cap reached";
      break;
    }
    const Vec3 x = walker.position();
    // The furthest guide point within subgoal_spacing of X: the same index as testing every
    // point ahead, found segment by segment (subgoal_guide.hpp) instead of over the whole guide.
    progress = guide_index.furthestWithin(x, progress, cfg_.subgoal_spacing * cfg_.subgoal_spacing);

    if (subgoal >= 0) {
      // Ours: restore the final goal once it is in line of sight. Restoring it right after the
      // first sub-goal (Alg. 3 read literally) sends the walker straight back into the trap.
      if (goalInSight(x)) {
        subgoal = -1;
        walker.resetStallWindow();
      } else {
        // The sub-goal moves along the global path, staying `subgoal_lookahead` ahead.
        const int before = subgoal;
        subgoal = std::max(subgoal, progress);
        while (subgoal < last && (guide[static_cast<size_t>(subgoal)] - x).norm() < cfg_.subgoal_lookahead) ++subgoal;
        if (subgoal != before) walker.resetStallWindow();
      }
    }

    const bool to_subgoal = subgoal >= 0;
    const Vec3& target = to_subgoal ? guide[static_cast<size_t>(subgoal)] : problem.goal_W;
    const detail::StepOutcome outcome = walker.step(target, to_subgoal ? Stage::SubGoal : Stage::Iapf);
    if (outcome == detail::StepOutcome::ReachedGoal && (!to_subgoal || subgoal == last)) {
      result.status = PlanStatus::Exact;
      break;
    }
    const bool stuck = outcome == detail::StepOutcome::ZeroForce || outcome == detail::StepOutcome::Blocked || walker.stalled();
    if (!stuck) continue;
    ++result.stats.local_minimum_escapes;
    if (to_subgoal) {
      // Stuck again on the way to a sub-goal: fly straight to a guide point it can see.
      if (!escapeAlongGuide()) {
        result.message = "no guide point reachable from the walked path";
        break;
      }
      subgoal = std::min(last, progress + 1);
      continue;
    }
    if (world.isSegmentFree(walker.position(), problem.goal_W, radius)) {
      // Stuck with the goal in sight (e.g. held off by the repulsion of an obstacle next to it):
      // fly the free straight line in.
      walker.walkStraight(problem.goal_W, Stage::SubGoal);
      result.status = PlanStatus::Exact;
      break;
    }
    // Alg. 3 MinDist(): the nearest global-path point ahead of the furthest index reached.
    int chosen = last;
    double chosen_d = std::numeric_limits<double>::infinity();
    for (int j = std::min(progress + 1, last); j <= last; ++j) {
      const double d = (guide[static_cast<size_t>(j)] - walker.position()).norm();
      if (d < chosen_d) {
        chosen = j;
        chosen_d = d;
      }
    }
    subgoal = chosen;
    walker.resetStallWindow();
  }
  if (result.status == PlanStatus::LocalMinimum && cfg_.fallback) {
    // Ours, the guarantee of SPEC "Sub-goals": the local stage failed (step cap, or no guide
    // point in sight) although IRRT found a path. Finish along the global path: join it where
    // the walk sees it, or else fall back to the global path itself.
    if (escapeAlongGuide()) {
      for (int j = progress + 1; j <= last; ++j) walker.walkStraight(guide[static_cast<size_t>(j)], Stage::Irrt);
    } else {
      walker.truncate(1);
      for (int j = 1; j <= last; ++j) walker.walkStraight(guide[static_cast<size_t>(j)], Stage::Irrt);
    }
    result.status = PlanStatus::Exact;
    result.stats.fallback_used = true;
    result.message = "local stage: " + result.message + "; finished along the global path";
  }
  const auto t2 = std::chrono::steady_clock::now();
  result.path = std::move(walker.path());
  if (result.status == PlanStatus::Exact) result.path.back().stage = Stage::Goal;
  result.stats.iterations = iteration;
  result.stats.direction_corrections = walker.directionCorrections();
  result.stats.stage_times.push_back({"iapf", seconds(t1, t2)});
  result.stats.total_seconds = seconds(t0, t2);
  detail::finishResult(world, result);
  return result;
}

}  // namespace gapf::planning
