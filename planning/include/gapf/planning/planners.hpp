#pragma once
// The paper's planners behind the one contract of planner.hpp.
#include "gapf/planning/config.hpp"
#include "gapf/planning/planner.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gapf {
class ParamVisitor;  // gapf/common/param_visitor.hpp
}

namespace gapf::planning {

// APF (Eq. 1-5) and IAPF (Eq. 8-13): a potential-field walk with local-minimum detection. Without
// a global path a local minimum is a failure (status LocalMinimum, path so far).
class ApfPlanner final : public Planner {
 public:
  ApfPlanner(std::string name, const ApfConfig& cfg);
  std::string name() const override { return name_; }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

 private:
  PlanResult walk(const PlanningProblem& problem, const World& world, const StopCondition& stop) const;
  std::string name_;
  ApfConfig cfg_;
};

// RRT (Alg. 1) and IRRT (Alg. 2, with goal bias and a rejection cap when cfg.potential_guided).
class RrtPlanner final : public Planner {
 public:
  RrtPlanner(std::string name, const RrtConfig& cfg);
  std::string name() const override { return name_; }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

 private:
  PlanResult grow(const PlanningProblem& problem, const World& world, const StopCondition& stop) const;
  std::string name_;
  RrtConfig cfg_;
};

// G-APF (Alg. 3): IRRT global path, then IAPF from start to goal, taking sub-goals from the global
// path whenever the IAPF walk reaches a local minimum. Planning time includes both stages.
class GapfPlanner final : public Planner {
 public:
  explicit GapfPlanner(const GapfConfig& cfg);
  std::string name() const override { return "gapf"; }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

 private:
  GapfConfig cfg_;
};

// One row per planner, the only place planner names are spelt out (factory.cpp): the factory,
// the JSON reader and writer of the "planners" sections, the post-processing lookup and the
// README's parameter table all go through it. Order: the order of plannerNames().
struct PlannerEntry {
  const char* name;                                         // factory name = JSON section key
  std::unique_ptr<Planner> (*make)(const PlannerConfigs&);  // the bare planner, without post-processing
  void (*params)(ParamVisitor&, PlannerConfigs&);           // the section's parameters (params.hpp)
  // Its post-processing settings; their default is PathProcessingConfigs{}.*post (config.hpp).
  PathProcessingConfig PathProcessingConfigs::*post;
};
const std::vector<PlannerEntry>& plannerTable();
// nullptr for an unknown name.
const PlannerEntry* findPlanner(const std::string& name);

// The explicit factory over plannerTable(): "apf", "iapf", "rrt", "irrt", "gapf", "apf_pso",
// "mod_rrt_star" (baselines.hpp). A planner whose PathProcessingConfig (configs.post) enables
// shortcutting or smoothing comes wrapped in a ProcessedPlanner (path_processing.hpp); G-APF's
// default has both. Throws gapf::InputError for an unknown name, listing the known ones.
std::unique_ptr<Planner> makePlanner(const std::string& name, const PlannerConfigs& configs = {});
std::vector<std::string> plannerNames();
// "unknown planner '<name>' (known: apf, iapf, ...)": makePlanner's message, and the CLI's.
std::string unknownPlannerMessage(const std::string& name);

namespace detail {
// Shared by every planner: checks the problem (throws std::invalid_argument for misuse such as
// no CollisionWorld or non-finite coordinates) and returns InvalidStart/InvalidGoal results, or
// std::nullopt when the problem is valid.
std::optional<PlanResult> checkProblem(const PlanningProblem& problem);
// The problem's interfaces as one World, for planners that use both (most do), resolved once per
// solve: PlanningProblem::world itself when the two are one World (the usual case: planners query
// it directly); otherwise a layer that forwards every query, including the optional ones that a
// world may answer better than their defaults, to its interface. A threat query on a problem
// without a ThreatField throws std::invalid_argument.
class ProblemWorld {
 public:
  explicit ProblemWorld(const PlanningProblem& problem);
  const World& get() const { return *world_; }

 private:
  std::unique_ptr<const World> forwarding_;  // only when the interfaces are not one World
  const World* world_ = nullptr;
};

// Fills length, and min_clearance unless the problem says not to (report_min_clearance).
void finishResult(const PlanningProblem& problem, PlanResult& result);
// The frame of a one-stage planner's solve(): checkProblem (its result when the problem is
// invalid), the ProblemWorld resolved once, `search` in it, timed from the start as the one stage
// `stage` (stats.total_seconds, stats.stage_times), then finishResult.
PlanResult solveTimed(const PlanningProblem& problem, const std::string& stage,
                      const std::function<PlanResult(const World& world)>& search);
// Planners sample and place nodes only within +-kMaxCoordinate [m] on each axis: beyond ~1e154 m
// squared distances overflow a double, so nearest-node queries would compare infinities
// (bounds of 1e308). Start and goal beyond it are invalid. 1e150 m is far beyond any
// map; the clip keeps every planner correct at any bounds.
inline constexpr double kMaxCoordinate = 1e150;
Aabb samplingBounds(const Aabb& bounds);
}  // namespace detail

}  // namespace gapf::planning
