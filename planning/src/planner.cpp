#include "gapf/planning/planner.hpp"

#include <algorithm>
#include <cmath>

namespace gapf::planning {

std::string_view toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Exact: return "exact";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::LocalMinimum: return "local_minimum";
    case PlanStatus::Infeasible: return "infeasible";
  }
  return "unknown";
}

std::string_view toString(Stage s) {
  switch (s) {
    case Stage::Start: return "start";
    case Stage::Rrt: return "rrt";
    case Stage::Irrt: return "irrt";
    case Stage::Apf: return "apf";
    case Stage::Iapf: return "iapf";
    case Stage::SubGoal: return "sub-goal";
    case Stage::Goal: return "goal";
    case Stage::Shortcut: return "shortcut";
  }
  return "unknown";
}

StopCondition StopCondition::after(std::chrono::duration<double> budget, std::uint64_t max_iterations) {
  StopCondition s;
  s.max_iterations_ = max_iterations;
  const Clock::time_point now = Clock::now();
  const double b = budget.count();
  if (!(b > 0.0)) {
    s.deadline_ = now;  // zero, negative, NaN: nothing left to spend
    return s;
  }
  // duration_cast of a double beyond the clock's int64 nanoseconds is undefined (inf and
  // 1e10 s gave an instant timeout). Compare in double first; what is left until the clock's end
  // is ~292 years from its epoch.
  const double left = std::chrono::duration<double>(Clock::time_point::max() - now).count();
  if (b >= left) return s;  // no deadline
  s.deadline_ = now + std::chrono::duration_cast<Clock::duration>(budget);
  return s;
}

StopCondition StopCondition::iterations(std::uint64_t max_iterations) {
  StopCondition s;
  s.max_iterations_ = max_iterations;
  return s;
}

StopCondition StopCondition::cancelledBy(const std::atomic<bool>* flag) {
  StopCondition s;
  if (flag) s.cancel_flags_.push_back(flag);
  return s;
}

StopCondition StopCondition::operator&&(const StopCondition& other) const {
  StopCondition s;
  s.deadline_ = std::min(deadline_, other.deadline_);
  s.max_iterations_ = std::min(max_iterations_, other.max_iterations_);
  s.cancel_flags_ = cancel_flags_;
  s.cancel_flags_.insert(s.cancel_flags_.end(), other.cancel_flags_.begin(), other.cancel_flags_.end());
  return s;
}

bool StopCondition::expired() const {
  for (const std::atomic<bool>* f : cancel_flags_)
    if (f->load(std::memory_order_relaxed)) return true;
  return deadline_ != Clock::time_point::max() && Clock::now() >= deadline_;
}

bool StopCondition::shouldStop(std::uint64_t iteration) const {
  if (iteration >= max_iterations_) return true;
  if (iteration % 64 != 0) return false;
  return expired();
}

double pathLength(const std::vector<Waypoint>& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i].p_W - path[i - 1].p_W).norm();
  return length;
}

std::vector<std::pair<Stage, double>> metresByStage(const std::vector<Waypoint>& path) {
  std::vector<std::pair<Stage, double>> out;  // in order of first appearance (deterministic)
  for (size_t i = 1; i < path.size(); ++i) {
    const Stage s = segmentStage(path[i - 1], path[i]);
    const double m = (path[i].p_W - path[i - 1].p_W).norm();
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == s; });
    if (it == out.end()) out.emplace_back(s, m);
    else it->second += m;
  }
  return out;
}

double pathClearance(const CollisionWorld& world, const std::vector<Waypoint>& path, double spacing) {
  if (path.empty()) return 0.0;
  // Each segment below the running minimum only: the world skips what cannot lower it.
  double best = world.clearance(path.front().p_W);
  for (size_t i = 1; i < path.size(); ++i) best = world.segmentClearance(path[i - 1].p_W, path[i].p_W, best, spacing);
  return best;
}

}  // namespace gapf::planning
