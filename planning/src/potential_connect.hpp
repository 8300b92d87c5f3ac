#pragma once
// Internal: G-APF's own global stage, potential-guided bidirectional RRT-Connect (ConnectConfig
// in config.hpp; planning/README.md "G-APF's global stage"). The literal Alg. 2 stays RrtPlanner.
#include "gapf/planning/config.hpp"
#include "gapf/planning/planner.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gapf::planning::detail {

struct GlobalPath {
  PlanStatus status = PlanStatus::Infeasible;  // Exact once at least one candidate connected
  std::vector<Waypoint> path;                  // start..goal (Stage::Irrt inside); partial on failure
  SearchTree tree;                              // both trees of the kept candidate, for plots
  std::uint64_t iterations = 0;                 // samples drawn, over every candidate
  std::uint64_t rejected = 0;  // samples refused by the potential test (by its attractive bound, or in full once their extension was free) or the informed bound
  std::uint64_t candidates = 0;                 // candidates that connected
  std::string message;
};

// One iteration = one sample drawn (and the extension and connection it triggers), counted from
// `first_iteration` on the stop condition.
GlobalPath potentialConnect(const PlanningProblem& problem, const ConnectConfig& cfg, const StopCondition& stop,
                            std::uint64_t first_iteration = 0);

}  // namespace gapf::planning::detail
