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

// Stage 1: the global path, by the potential-guided RRT-Connect (ours, the default) or by IRRT
// (Alg. 2), in the planner's result form.
PlanResult globalStage(const PlanningProblem& problem, const GapfConfig& cfg, const StopCondition& stop) {
  PlanResult global;
  if (cfg.global == "connect") {
    detail::GlobalPath g = detail::potentialConnect(problem, cfg.connect, stop);
    global.status = g.status;
    global.path = std::move(g.path);
    global.tree = std::move(g.tree);
    global.message = std::move(g.message);
    global.stats.iterations = g.iterations;
    global.stats.rejected_samples = g.rejected;
    global.stats.global_candidates = g.candidates;
  } else {
    RrtPlanner irrt("irrt", cfg.irrt);
    global = irrt.solve(problem, stop);
    global.stats.global_candidates = global.status == PlanStatus::Exact ? 1 : 0;
  }
  return global;
}

// escapeAlongGuide's scan back from the walk's end before it jumps to where the walk left the guide.
constexpr size_t kEscapeScan = 32;

// Stage 2: IAPF with sub-goals from the global path (Alg. 3), one object per solve: the walker,
// the guide (the global path resampled at <= subgoal_spacing, so that sub-goals are dense along
// it), how far along the guide the walk has come and the active sub-goal.
class LocalStage {
 public:
  LocalStage(const PlanningProblem& problem, const GapfConfig& cfg, const std::vector<Waypoint>& global_path)
      : problem_(problem),
        problem_world_(problem),
        world_(problem_world_.get()),
        cfg_(cfg),
        radius_(problem.safety_radius),
        guide_index_(global_path, cfg.subgoal_spacing),
        guide_(guide_index_.points()),
        last_(guide_index_.last()),
        walker_(world_, cfg.iapf, radius_, problem.start_W) {}

  // Walks until the goal, the stop condition, the step cap or a dead end; `iteration` counts on
  // from the global stage's. Sets result.status (Exact, Timeout or LocalMinimum), message and
  // local_minimum_escapes.
  void walk(const StopCondition& stop, std::uint64_t& iteration, PlanResult& result);
  // Ours, the guarantee of SPEC "Sub-goals": the local stage failed (step cap, or no guide point
  // in sight) although the global stage found a path. Finish along the global path: join it where
  // the walk sees it, or else fall back to the global path itself.
  void finishAlongGuide(PlanResult& result);

  std::vector<Waypoint>& path() { return walker_.path(); }
  std::uint64_t directionCorrections() const { return walker_.directionCorrections(); }

 private:
  int visibleAhead(const Vec3& x);
  bool escapeAlongGuide();
  bool goalInSight(const Vec3& x);
  void followSubgoal(const Vec3& x);
  int nearestGuidePointAhead() const;

  const PlanningProblem& problem_;
  const detail::ProblemWorld problem_world_;
  const World& world_;
  const GapfConfig& cfg_;
  const double radius_;
  const detail::SubgoalGuide guide_index_;
  const std::vector<Vec3>& guide_;
  const int last_;
  detail::ApfStepper walker_;
  int progress_ = 0;  // furthest guide index reached so far
  size_t on_guide_at_ = 1;  // the walked path's size when progress_ last grew
  int subgoal_ = -1;  // active sub-goal index, -1 = heading for the final goal
  std::vector<std::pair<double, int>> by_distance_;  // visibleAhead's scratch
  // goalInSight's certificate (see there).
  Vec3 blocked_at_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  double blocked_within_ = 0.0;
};

// Nearest guide point ahead of `progress_` that X sees along a free segment (the first such index
// among equally near ones); -1 if none. The points are tried nearest first, so the first free
// segment decides and the farther points need no segment check.
int LocalStage::visibleAhead(const Vec3& x) {
  by_distance_.clear();
  for (int j = progress_ + 1; j <= last_; ++j) {
    const double d = (guide_[static_cast<size_t>(j)] - x).norm();
    if (d < std::numeric_limits<double>::infinity()) by_distance_.push_back({d, j});
  }
  // A min-heap on (distance, index): only as many points are ordered as are tried.
  const auto farther = [](const std::pair<double, int>& a, const std::pair<double, int>& b) { return a > b; };
  std::make_heap(by_distance_.begin(), by_distance_.end(), farther);
  while (!by_distance_.empty()) {
    std::pop_heap(by_distance_.begin(), by_distance_.end(), farther);
    const int j = by_distance_.back().second;
    by_distance_.pop_back();
    if (world_.isSegmentFree(x, guide_[static_cast<size_t>(j)], radius_)) return j;
  }
  return -1;
}

// Ours: when even the sub-goal attraction stalls, fly straight to a visible guide point, cutting
// the walk back to the last point that sees one if needed. The walked path and the guide are both
// free and the start sees guide[1], so this always succeeds, and progress grows with every
// escape: G-APF finishes whenever the global stage found a path.
bool LocalStage::escapeAlongGuide() {
  auto& path = walker_.path();
  auto escapeFrom = [&](size_t n) {
    const int j = visibleAhead(path[n - 1].p_W);
    if (j < 0) return false;
    walker_.truncate(n);
    walker_.walkStraight(guide_[static_cast<size_t>(j)], Stage::SubGoal);
    progress_ = j;
    on_guide_at_ = path.size();
    return true;
  };
  // Back from the walk's end, at most kEscapeScan points, then the point where it last came
  // within subgoal_spacing of the guide (it left the guide there for the dead end it is in: each
  // point in between that sees no guide point costs a segment check to every guide point ahead,
  // which on long routes through walls was most of the local stage's time), then every point
  // back to the start.
  const size_t end = path.size();
  const size_t left = std::min(on_guide_at_, end);
  for (size_t n = end; n > left && n + kEscapeScan > end; --n)
    if (escapeFrom(n)) return true;
  if (escapeFrom(left)) return true;
  for (size_t n = left - 1; n >= 1; --n)
    if (escapeFrom(n)) return true;
  return false;
}

// The final goal's line of sight, tested at every step in sub-goal mode. A blocked line
// certifies itself for a while (CollisionWorld::segmentBlocker): every segment x'-goal with
// |x' - x| < the blocker's margin is blocked too, so those steps need no check; the answers are
// the exact check's.
bool LocalStage::goalInSight(const Vec3& x) {
  if ((x - blocked_at_).norm() < blocked_within_) return false;
  const world::SegmentBlock block = world_.segmentBlocker(x, problem_.goal_W, radius_);
  if (!block.blocked) return true;
  blocked_at_ = x;
  blocked_within_ = block.stays_blocked_within;
  return false;
}

// In sub-goal mode, before each step. Ours: restore the final goal once it is in line of sight
// (restoring it right after the first sub-goal, Alg. 3 read literally, sends the walker straight
// back into the trap); else the sub-goal moves along the global path, staying
// `subgoal_lookahead` ahead.
void LocalStage::followSubgoal(const Vec3& x) {
  if (goalInSight(x)) {
    subgoal_ = -1;
    walker_.resetStallWindow();
    return;
  }
  const int before = subgoal_;
  subgoal_ = std::max(subgoal_, progress_);
  while (subgoal_ < last_ && (guide_[static_cast<size_t>(subgoal_)] - x).norm() < cfg_.subgoal_lookahead) ++subgoal_;
  if (subgoal_ != before) walker_.resetStallWindow();
}

// Alg. 3 MinDist(): the nearest global-path point ahead of the furthest index reached.
int LocalStage::nearestGuidePointAhead() const {
  int chosen = last_;
  double chosen_d = std::numeric_limits<double>::infinity();
  for (int j = std::min(progress_ + 1, last_); j <= last_; ++j) {
    const double d = (guide_[static_cast<size_t>(j)] - walker_.position()).norm();
    if (d < chosen_d) {
      chosen = j;
      chosen_d = d;
    }
  }
  return chosen;
}

void LocalStage::walk(const StopCondition& stop, std::uint64_t& iteration, PlanResult& result) {
  result.status = PlanStatus::LocalMinimum;
  std::uint64_t steps = 0;
  for (;; ++iteration, ++steps) {
    if (stop.shouldStop(iteration)) {
      result.status = PlanStatus::Timeout;
      result.message = "stop condition reached during the local stage";
      return;
    }
    if (steps >= cfg_.iapf.max_steps) {
      result.message = "local stage step cap reached";
      return;
    }
    const Vec3 x = walker_.position();
    // The furthest guide point within subgoal_spacing of X: the same index as testing every point
    // ahead, found segment by segment (subgoal_guide.hpp) instead of over the whole guide.
    const int before = progress_;
    progress_ = guide_index_.furthestWithin(x, progress_, cfg_.subgoal_spacing * cfg_.subgoal_spacing);
    if (progress_ > before) on_guide_at_ = walker_.path().size();
    if (subgoal_ >= 0) followSubgoal(x);

    const bool to_subgoal = subgoal_ >= 0;
    const Vec3& target = to_subgoal ? guide_[static_cast<size_t>(subgoal_)] : problem_.goal_W;
    const detail::StepOutcome outcome = walker_.step(target, to_subgoal ? Stage::SubGoal : Stage::Iapf);
    if (outcome == detail::StepOutcome::ReachedGoal && (!to_subgoal || subgoal_ == last_)) {
      result.status = PlanStatus::Exact;
      return;
    }
    const bool stuck = outcome == detail::StepOutcome::ZeroForce || outcome == detail::StepOutcome::Blocked || walker_.stalled();
    if (!stuck) continue;
    ++result.stats.local_minimum_escapes;
    if (to_subgoal) {
      // Stuck again on the way to a sub-goal: fly straight to a guide point it can see.
      if (!escapeAlongGuide()) {
        result.message = "no guide point reachable from the walked path";
        return;
      }
      subgoal_ = std::min(last_, progress_ + 1);
      continue;
    }
    if (world_.isSegmentFree(walker_.position(), problem_.goal_W, radius_)) {
      // Stuck with the goal in sight (e.g. held off by the repulsion of an obstacle next to it):
      // fly the free straight line in.
      walker_.walkStraight(problem_.goal_W, Stage::SubGoal);
      result.status = PlanStatus::Exact;
      return;
    }
    subgoal_ = nearestGuidePointAhead();
    walker_.resetStallWindow();
  }
}

void LocalStage::finishAlongGuide(PlanResult& result) {
  if (escapeAlongGuide()) {
    for (int j = progress_ + 1; j <= last_; ++j) walker_.walkStraight(guide_[static_cast<size_t>(j)], Stage::Irrt);
  } else {
    walker_.truncate(1);
    for (int j = 1; j <= last_; ++j) walker_.walkStraight(guide_[static_cast<size_t>(j)], Stage::Irrt);
  }
  result.status = PlanStatus::Exact;
  result.stats.fallback_used = true;
  result.message = "local stage: " + result.message + "; finished along the global path";
}

}  // namespace

GapfPlanner::GapfPlanner(const GapfConfig& cfg) : cfg_(cfg) {
  validateParams(cfg_, "gapf");  // the ranges declared in params.cpp
}

PlanResult GapfPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto invalid = detail::checkProblem(problem)) return *invalid;
  PlanResult global = globalStage(problem, cfg_, stop);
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
    detail::finishResult(problem, result);
    return result;
  }

  LocalStage local(problem, cfg_, global.path);
  std::uint64_t iteration = global.stats.iterations;
  local.walk(stop, iteration, result);
  if (result.status == PlanStatus::LocalMinimum && cfg_.fallback) local.finishAlongGuide(result);
  const auto t2 = std::chrono::steady_clock::now();
  result.path = std::move(local.path());
  if (result.status == PlanStatus::Exact) result.path.back().stage = Stage::Goal;
  result.stats.iterations = iteration;
  result.stats.direction_corrections = local.directionCorrections();
  result.stats.stage_times.push_back({"iapf", seconds(t1, t2)});
  result.stats.total_seconds = seconds(t0, t2);
  detail::finishResult(problem, result);
  return result;
}

}  // namespace gapf::planning
