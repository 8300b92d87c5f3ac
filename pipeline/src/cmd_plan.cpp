// gapf plan: one scenario world -> one path.json.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "cli_checks.hpp"
#include "cli_params.hpp"
#include "common_flags.hpp"
#include "path_document.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace gapf::pipeline {
namespace {

struct PlanOptions {
  std::string scenario;
  DeclaredOptions settings;  // PlanConfig (run_params.cpp): --planner, --seed, --time-limit
  std::string out = "path.json";
  bool tree = false;
  bool timings = true;
  bool quiet = false;
};

int runPlan(const PlanOptions& opt) {
  applyQuiet(opt.quiet);
  refuseOutputOverInput(opt.out, {opt.scenario});
  std::FILE* const so = summaryStream(opt.out);
  planning::Scenario scenario = planning::loadScenario(opt.scenario);
  // The options given override the scenario's values (an unknown --planner is refused by CLI11).
  PlanConfig settings = planConfigOf(scenario);
  opt.settings.apply(settings);
  applyPlanConfig(settings, scenario);
  if (planning::findPlanner(scenario.planner) == nullptr)
    throw InputError(planning::unknownPlannerMessage(scenario.planner), {opt.scenario, 0, "planner"});
  const auto world = planning::makeWorld(scenario);
  auto planner = planning::makePlanner(scenario.planner, scenario.planners);
  const planning::PlanResult result = planner->solve(scenario.problem(*world), scenario.stop.make());

  if (result.status == planning::PlanStatus::InvalidStart || result.status == planning::PlanStatus::InvalidGoal)
    throw InputError(opt.scenario + ": " + result.message);

  nlohmann::json doc = pathDocument({planner->name(), &scenario.planners, scenario.seed, scenario.safety_radius,
                                      {{"enu", planning::toJson(scenario.start_W)}}, {{"enu", planning::toJson(scenario.goal_W)}},
                                      (scenario.goal_W - scenario.start_W).norm(), &result, opt.tree, opt.timings});
  doc["scenario"] = {{"name", scenario.name}, {"file", opt.scenario}};
  // The planning volume, which gapf export checks every waypoint against.
  doc["bounds"] = {{"min", planning::toJson(world->bounds().min)}, {"max", planning::toJson(world->bounds().max)}};
  // A world of primitives lists them, each with its Eq. 7 threat distance; a voxel map has none.
  if (!scenario.map) {
    nlohmann::json obstacles = nlohmann::json::array();
    for (const Obstacle& o : scenario.obstacles)
      obstacles.push_back(planning::obstacleJson(o, threatDistance(o.cls, o.confidence, scenario.threat)));
    doc["obstacles"] = obstacles;
  }
  writeFileAtomically(opt.out, doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");

  if (opt.quiet) return result.status == planning::PlanStatus::Exact ? 0 : 1;
  std::fprintf(so, "scenario   %s (%s)\n", scenario.name.c_str(), opt.scenario.c_str());
  std::fprintf(so, "planner    %s, seed %llu\n", planner->name().c_str(), static_cast<unsigned long long>(scenario.seed));
  std::fprintf(so, "status     %s%s\n", std::string(planning::toString(result.status)).c_str(),
              result.status == planning::PlanStatus::Exact ? "" : " (partial path written)");
  if (!result.message.empty() && result.status != planning::PlanStatus::Exact) std::fprintf(so, "detail     %s\n", result.message.c_str());
  std::fprintf(so, "length     %.3f m (straight line %.3f m)\n", result.length, (scenario.goal_W - scenario.start_W).norm());
  std::fprintf(so, "clearance  %.3f m (safety radius %.2f m)\n", result.min_clearance, scenario.safety_radius);
  std::fprintf(so, "waypoints  %zu, local-minimum escapes %llu, direction corrections %llu\n", result.path.size(),
              static_cast<unsigned long long>(result.stats.local_minimum_escapes),
              static_cast<unsigned long long>(result.stats.direction_corrections));
  if (result.stats.fallback_used) std::fprintf(so, "fallback   the local stage failed; finished along the global path\n");
  std::fprintf(so, "time       %.4f s", result.stats.total_seconds);
  for (const auto& t : result.stats.stage_times) std::fprintf(so, "  %s %.4f s", t.stage.c_str(), t.seconds);
  std::fprintf(so, "\nwritten    %s\n", opt.out.c_str());
  return result.status == planning::PlanStatus::Exact ? 0 : 1;
}

}  // namespace

void addPlanCommand(CLI::App& app, CommandContext& ctx) {
  auto opt = std::make_shared<PlanOptions>();
  auto* sub = app.add_subcommand("plan", "Plan a path through a scenario world and write path.json");
  sub->add_option("--scenario", opt->scenario, "Scenario JSON (gapf.scenario v1), e.g. data/scenarios/paper-complex.json")
      ->required();
  opt->settings.add(*sub, planConfigOf(planning::Scenario{}), {"planner", "seed", "time_limit_s"}, "the scenario's");
  sub->add_option("--out", opt->out, "Output path JSON")->capture_default_str();
  sub->add_flag("--tree", opt->tree, "Also write the RRT tree into path.json (for plots)");
  addNoTimingsFlag(*sub, opt->timings, "path.json");
  addQuietFlag(*sub, opt->quiet);
  sub->callback([opt, &ctx] { ctx.exit_code = runPlan(*opt); });
}

}  // namespace gapf::pipeline
