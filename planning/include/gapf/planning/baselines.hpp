#pragma once
// The paper's two remaining baselines behind the one planner contract (factory names "apf_pso" and
// "mod_rrt_star"). Both papers are described only briefly in the G-APF paper; tools/bench/README.md
// ("Baselines") lists what is taken from the cited papers and what is ours.
#include "gapf/planning/config.hpp"
#include "gapf/planning/planner.hpp"

#include <string>
#include <vector>

namespace gapf::planning {

// APF-PSO (ref [43]; the paper's related work, [30], describes it: "the length and smoothness of
// the global path are used as a fitness function for PSO to obtain the obstacle impact area, the
// gravitational coefficient, and the repulsive force in the APF"). A swarm over (k_att, k_rep,
// threat-distance scale); each particle's fitness is one full APF walk from start to goal. The
// result is the best particle's walk; its planning time includes every evaluation.
class ApfPsoPlanner final : public Planner {
 public:
  explicit ApfPsoPlanner(const ApfPsoConfig& cfg);
  std::string name() const override { return "apf_pso"; }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

  // Best fitness of the swarm after each iteration of the last solve() (non-increasing).
  const std::vector<double>& fitnessHistory() const { return history_; }

 private:
  PlanResult search(const PlanningProblem& problem, const World& world, const StopCondition& stop);
  ApfPsoConfig cfg_;
  std::vector<double> history_;
};

// MOD-RRT* (ref [44], Qi, Yang and Sun, IEEE Trans. Ind. Electron. 2021), its path-generation
// procedure for a static world: a modified RRT* (choose-parent and rewire by path length in a fixed
// radius) grown past the first solution; among the candidate goal connections the path is chosen
// by Pareto dominance over (length, smoothness = sum of turning angles), then shortcut. The
// replanning procedure for moving obstacles has no counterpart in these static benchmarks.
class ModRrtStarPlanner final : public Planner {
 public:
  explicit ModRrtStarPlanner(const ModRrtStarConfig& cfg);
  std::string name() const override { return "mod_rrt_star"; }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

 private:
  PlanResult grow(const PlanningProblem& problem, const World& world, const StopCondition& stop) const;
  ModRrtStarConfig cfg_;
};

// Sum of turning angles at the interior waypoints [rad] (the smoothness objective of both).
double turningAngleSum(const std::vector<Waypoint>& path);

}  // namespace gapf::planning
