#include "apf_stepper.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace gapf::planning {

namespace detail {

std::optional<PlanResult> checkProblem(const PlanningProblem& problem) {
  if (problem.collision == nullptr) throw std::invalid_argument("planning problem has no CollisionWorld");
  if (!problem.start_W.allFinite()) throw std::invalid_argument("start must be finite");
  if (!problem.goal_W.allFinite()) throw std::invalid_argument("goal must be finite");
  if (!(problem.safety_radius >= 0.0)) throw std::invalid_argument("safety radius must be >= 0");
  const CollisionWorld& w = *problem.collision;
  auto invalid = [&](PlanStatus s, const Vec3& p, const char* what) {
    PlanResult r;
    r.status = s;
    const bool inside = w.bounds().contains(p);
    r.message = std::string(what) + (inside ? " is closer than the safety radius to an obstacle"
                                            : " is outside the world bounds");
    return r;
  };
  auto beyond = [&](PlanStatus s, const char* what) {
    PlanResult r;
    r.status = s;
    r.message = std::string(what) + " is beyond +-1e150 m, where the planners' distances overflow";
    return r;
  };
  if (problem.start_W.cwiseAbs().maxCoeff() > kMaxCoordinate) return beyond(PlanStatus::InvalidStart, "start");
  if (problem.goal_W.cwiseAbs().maxCoeff() > kMaxCoordinate) return beyond(PlanStatus::InvalidGoal, "goal");
  if (!w.isFree(problem.start_W, problem.safety_radius)) return invalid(PlanStatus::InvalidStart, problem.start_W, "start");
  if (!w.isFree(problem.goal_W, problem.safety_radius)) return invalid(PlanStatus::InvalidGoal, problem.goal_W, "goal");
  return std::nullopt;
}

Aabb samplingBounds(const Aabb& bounds) {
  Aabb b = bounds;
  for (int i = 0; i < 3; ++i) {
    b.min[i] = std::clamp(b.min[i], -kMaxCoordinate, kMaxCoordinate);
    b.max[i] = std::clamp(b.max[i], -kMaxCoordinate, kMaxCoordinate);
  }
  return b;
}

namespace {
// Two interfaces as one World: forwards each query to the one it belongs to.
class Forwarding final : public World {
 public:
  Forwarding(const CollisionWorld& collision, const ThreatField* threats) : collision_(collision), threats_(threats) {}

  Aabb bounds() const override { return collision_.bounds(); }
  bool isFree(const Vec3& p_W, double radius) const override { return collision_.isFree(p_W, radius); }
  bool isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const override {
    return collision_.isSegmentFree(a_W, b_W, radius);
  }
  double clearance(const Vec3& p_W) const override { return collision_.clearance(p_W); }
  world::SegmentBlock segmentBlocker(const Vec3& a_W, const Vec3& b_W, double radius) const override {
    return collision_.segmentBlocker(a_W, b_W, radius);
  }
  double segmentClearance(const Vec3& a_W, const Vec3& b_W, double bound, double spacing) const override {
    return collision_.segmentClearance(a_W, b_W, bound, spacing);
  }
  void gatherNear(const Vec3& p_W, double reach, double radius, world::NearSet& near) const override {
    collision_.gatherNear(p_W, reach, radius, near);
  }
  bool isSegmentFreeNear(const world::NearSet& near, const Vec3& a_W, const Vec3& b_W, double radius) const override {
    return collision_.isSegmentFreeNear(near, a_W, b_W, radius);
  }

  void nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const override {
    threats().nearObstacles(p_W, range, out);
  }
  double maxThreatDistance() const override { return threats().maxThreatDistance(); }
  bool exactNearSet() const override { return threats().exactNearSet(); }
  NearObstacle nearObstacle(int index, const Vec3& p_W) const override { return threats().nearObstacle(index, p_W); }

 private:
  const ThreatField& threats() const {
    if (threats_ == nullptr) throw std::invalid_argument("planning problem has no ThreatField (this planner needs one)");
    return *threats_;
  }
  const CollisionWorld& collision_;
  const ThreatField* threats_;
};

// PlanningProblem::world, if it is the problem's two interfaces (an upcast of each, compared).
const World* oneWorld(const PlanningProblem& problem) {
  const World* w = problem.world;
  if (w == nullptr) return nullptr;
  const bool both = static_cast<const CollisionWorld*>(w) == problem.collision && static_cast<const ThreatField*>(w) == problem.threats;
  return both ? w : nullptr;
}
}  // namespace

ProblemWorld::ProblemWorld(const PlanningProblem& problem) : world_(oneWorld(problem)) {
  if (world_ != nullptr) return;
  if (problem.collision == nullptr) throw std::invalid_argument("planning problem has no CollisionWorld");
  forwarding_ = std::make_unique<Forwarding>(*problem.collision, problem.threats);
  world_ = forwarding_.get();
}

void finishResult(const PlanningProblem& problem, PlanResult& result) {
  result.length = pathLength(result.path);
  result.min_clearance =
      result.path.empty() || !problem.report_min_clearance ? 0.0 : pathClearance(*problem.collision, result.path);
}

PlanResult solveTimed(const PlanningProblem& problem, const std::string& stage,
                      const std::function<PlanResult(const World& world)>& search) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto invalid = checkProblem(problem)) return *invalid;
  const ProblemWorld problem_world(problem);
  PlanResult result = search(problem_world.get());
  result.stats.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.stats.stage_times.push_back({stage, result.stats.total_seconds});
  finishResult(problem, result);
  return result;
}

}  // namespace detail

ApfPlanner::ApfPlanner(std::string name, const ApfConfig& cfg) : name_(std::move(name)), cfg_(cfg) {
  validateParams(cfg_, name_);  // the ranges declared in params.cpp
}

PlanResult ApfPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  return detail::solveTimed(problem, name_, [&](const World& world) { return walk(problem, world, stop); });
}

PlanResult ApfPlanner::walk(const PlanningProblem& problem, const World& world, const StopCondition& stop) const {
  const Stage stage = cfg_.potential.goal_weighting || cfg_.direction_weighting ? Stage::Iapf : Stage::Apf;

  detail::ApfStepper walker(world, cfg_, problem.safety_radius, problem.start_W);
  std::uint64_t iteration = 0;
  const detail::WalkEnd end = walker.walk(problem.goal_W, stage, cfg_.max_steps, stop, iteration);
  PlanResult result;
  result.status = detail::statusOf(end);
  result.message = detail::messageOf(end);
  result.path = std::move(walker.path());
  if (result.status == PlanStatus::Exact) result.path.back().stage = Stage::Goal;
  result.stats.iterations = iteration;
  result.stats.direction_corrections = walker.directionCorrections();
  return result;
}

}  // namespace gapf::planning
