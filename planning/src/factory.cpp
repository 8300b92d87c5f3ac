#include "gapf/common/input_error.hpp"
#include "gapf/planning/baselines.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"

#include <stdexcept>

namespace gapf::planning {

// The one planner table (planners.hpp): explicit rows, no static registration.
const std::vector<PlannerEntry>& plannerTable() {
  static const std::vector<PlannerEntry> table = {
      {"apf", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<ApfPlanner>("apf", c.apf); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.apf); }, &PathProcessingConfigs::apf},
      {"iapf", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<ApfPlanner>("iapf", c.iapf); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.iapf); }, &PathProcessingConfigs::iapf},
      {"rrt", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<RrtPlanner>("rrt", c.rrt); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.rrt); }, &PathProcessingConfigs::rrt},
      {"irrt", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<RrtPlanner>("irrt", c.irrt); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.irrt); }, &PathProcessingConfigs::irrt},
      {"gapf", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<GapfPlanner>(c.gapf); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.gapf); }, &PathProcessingConfigs::gapf},
      {"apf_pso", [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<ApfPsoPlanner>(c.apf_pso); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.apf_pso); }, &PathProcessingConfigs::apf_pso},
      {"mod_rrt_star",
       [](const PlannerConfigs& c) -> std::unique_ptr<Planner> { return std::make_unique<ModRrtStarPlanner>(c.mod_rrt_star); },
       [](ParamVisitor& v, PlannerConfigs& c) { visitParams(v, c.mod_rrt_star); }, &PathProcessingConfigs::mod_rrt_star},
  };
  return table;
}

const PlannerEntry* findPlanner(const std::string& name) {
  for (const PlannerEntry& e : plannerTable())
    if (name == e.name) return &e;
  return nullptr;
}

std::vector<std::string> plannerNames() {
  std::vector<std::string> names;
  for (const PlannerEntry& e : plannerTable()) names.emplace_back(e.name);
  return names;
}

std::string unknownPlannerMessage(const std::string& name) {
  std::string known;
  for (const auto& n : plannerNames()) known += (known.empty() ? "" : ", ") + n;
  return "unknown planner '" + name + "' (known: " + known + ")";
}

const PathProcessingConfig& pathProcessingFor(const std::string& planner, const PathProcessingConfigs& c) {
  const PlannerEntry* e = findPlanner(planner);
  if (e == nullptr) throw std::invalid_argument("no path-processing settings for planner '" + planner + "'");
  return c.*e->post;
}

PathProcessingConfig& pathProcessingFor(const std::string& planner, PathProcessingConfigs& c) {
  return const_cast<PathProcessingConfig&>(pathProcessingFor(planner, static_cast<const PathProcessingConfigs&>(c)));
}

std::unique_ptr<Planner> makePlanner(const std::string& name, const PlannerConfigs& configs) {
  const PlannerEntry* entry = findPlanner(name);
  if (entry == nullptr) throw InputError(unknownPlannerMessage(name));
  auto planner = entry->make(configs);
  // Post-processing wraps the planner (path_processing.hpp), so no planner's own code changes.
  const PathProcessingConfig& post = configs.post.*entry->post;
  if (post.shortcut || post.smooth) return std::make_unique<ProcessedPlanner>(std::move(planner), post);
  return planner;
}

}  // namespace gapf::planning
