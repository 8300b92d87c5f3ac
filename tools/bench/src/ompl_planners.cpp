// OMPL 1.5 planners through the same World as ours.
#include "bench.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <ctime>
#include <stdexcept>

namespace gapf::bench {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

Vec3 toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1], r->values[2]};
}

// Motions are checked exactly as ours are: the whole segment with the safety radius.
class WorldMotionValidator final : public ob::MotionValidator {
 public:
  WorldMotionValidator(const ob::SpaceInformationPtr& si, const planning::World& world, double radius)
      : ob::MotionValidator(si), world_(world), radius_(radius) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = world_.isSegmentFree(toVec(s1), toVec(s2), radius_);
    if (ok) ++valid_; else ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    // OMPL wants the last valid state along the motion: found by bisection on the segment.
    if (checkMotion(s1, s2)) return true;
    const Vec3 a = toVec(s1), b = toVec(s2);
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 20; ++i) {
      const double mid = 0.5 * (lo + hi);
      (world_.isSegmentFree(a, a + mid * (b - a), radius_) ? lo : hi) = mid;
    }
    if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
    last_valid.second = lo;
    return false;
  }

 private:
  const planning::World& world_;
  double radius_;
};

}  // namespace

std::vector<std::string> omplPlannerNames() {
  return {"ompl-rrtconnect", "ompl-rrtconnect+simplify", "ompl-rrtstar", "ompl-informed-rrtstar", "ompl-bitstar"};
}

bool isAnytime(const std::string& name) {
  return name == "ompl-rrtstar" || name == "ompl-informed-rrtstar" || name == "ompl-bitstar";
}

planning::PlanResult solveOmpl(const std::string& name, const BenchScenario& s, std::uint64_t seed, double time_limit_s,
                               bool cpu_time) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  // OMPL 1.5 seeds every RNG instance from one process-wide seed generator. setSeed after the
  // first RNG existed logs an error but does reseed that generator, so creating every OMPL
  // object after this call makes a trial depend on its seed only (within one process).
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
  const auto t0 = std::chrono::steady_clock::now();
  const planning::World& world = *s.world;
  const double radius = s.safety_radius;
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  const Aabb box = world.bounds();
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, box.min[i]);
    bounds.setHigh(i, box.max[i]);
  }
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  const auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker([&world, radius](const ob::State* st) { return world.isFree(toVec(st), radius); });
  si->setMotionValidator(std::make_shared<WorldMotionValidator>(si, world, radius));
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  for (int i = 0; i < 3; ++i) {
    start[i] = s.start_W[i];
    goal[i] = s.goal_W[i];
  }
  ss.setStartAndGoalStates(start, goal, 1e-6);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  // Never satisfied: the anytime planners use their whole budget.
  objective->setCostThreshold(ob::Cost(0.0));
  ss.setOptimizationObjective(objective);
  if (name == "ompl-rrtconnect" || name == "ompl-rrtconnect+simplify") ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  else if (name == "ompl-rrtstar") ss.setPlanner(std::make_shared<og::RRTstar>(si));
  else if (name == "ompl-informed-rrtstar") ss.setPlanner(std::make_shared<og::InformedRRTstar>(si));
  else if (name == "ompl-bitstar") ss.setPlanner(std::make_shared<og::BITstar>(si));
  else throw std::invalid_argument("unknown OMPL planner '" + name + "'");
  ss.setup();

  planning::PlanResult r;
  // The inline (unthreaded) timed condition, as our planners' StopCondition: ss.solve(double)
  // with a limit of 1 s or more starts a thread that polls the clock every millisecond, and
  // joining it added 0.3-7 ms of wall time to sub-millisecond RRTConnect solves.
  auto threadCpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double cpu_end = threadCpu() + time_limit_s;
  const ob::PlannerStatus status =
      cpu_time ? ss.solve(ob::PlannerTerminationCondition([&] { return threadCpu() > cpu_end; }))
               : ss.solve(ob::timedPlannerTerminationCondition(time_limit_s));
  const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION && ss.haveExactSolutionPath();
  if (ss.haveSolutionPath()) {
    if (exact && name == "ompl-rrtconnect+simplify") ss.simplifySolution();  // simplifyMax
    og::PathGeometric& path = ss.getSolutionPath();
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
      r.path.push_back({toVec(path.getState(i)), planning::Stage::Rrt});
    if (!r.path.empty()) {
      r.path.front().stage = planning::Stage::Start;
      r.path.back().stage = exact ? planning::Stage::Goal : planning::Stage::Rrt;
    }
  }
  r.status = exact ? planning::PlanStatus::Exact : planning::PlanStatus::Timeout;
  r.message = status.asString();
  r.stats.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.length = planning::pathLength(r.path);
  return r;
}

}  // namespace gapf::bench
