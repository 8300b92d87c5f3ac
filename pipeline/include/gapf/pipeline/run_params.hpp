#pragma once
// gapf run's own settings declared once (src/run_params.cpp), as the modules declare theirs
// (gapf/common/param_visitor.hpp): key, range, doc; the default is RunConfig's initialiser. They
// give gapf run's options (name, default, range, help: src/cli_params.hpp), the range check of
// a RunConfig (checkParams(cfg, "gapf run")) and the run-settings table of README.md "Settings".
//
// gapf plan's options (--planner, --seed, --time-limit) come from PlanConfig's declaration here,
// over the scenario's own values; a --config file of gapf run and gapf detect is read by
// loadConfigFile (mapping's sections by mapping's JSON adapter, "detect" by the detector's).
#include "gapf/common/param_visitor.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/run.hpp"
#include "gapf/planning/scenario.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace gapf::pipeline {

void visitParams(ParamVisitor& v, CoverageConfig& c);
void visitParams(ParamVisitor& v, RunConfig& c);  // the inflation (mapping's InflationConfig) inline

// gapf export's settings (--tolerance, --allow-partial, --cruise-speed, --hover-speed); the
// firmware and the home point are no numbers and stay written in cmd_export.cpp.
void visitParams(ParamVisitor& v, ThinningConfig& c);
void visitParams(ParamVisitor& v, ExportConfig& c);  // "thinning" nested
// gapf plot's settings (--size, --no-tree, --no-threat).
void visitParams(ParamVisitor& v, PlotConfig& c);

// The settings of a scenario that gapf plan's options override. Its values come from a
// scenario (planConfigOf), so that the defaults are planning::Scenario's, written once there.
struct PlanConfig {
  std::string planner;
  std::uint64_t seed = 0;
  double time_limit_s = 0.0;  // inf: no limit (the command line only; a scenario file's is finite)
};
void visitParams(ParamVisitor& v, PlanConfig& c);
PlanConfig planConfigOf(const planning::Scenario& s);
void applyPlanConfig(const PlanConfig& p, planning::Scenario& s);

// A --config file of gapf run and gapf detect: mapping's sections ("lift", "fusion", "attitude",
// "srt", "resolve", "octomap"; mapping/README.md "Settings") and "detect", the detector's
// (detect/README.md "Settings"). Every key is optional; an unknown key or an out-of-range value is
// an InputError naming the file and the key.
struct ConfigFile {
  mapping::MappingConfig mapping;
  detect::DetectorConfig detector;
};
ConfigFile loadConfigFile(const std::filesystem::path& path);

// The table of README.md "Settings" (between "run-settings:begin" and "run-settings:end"),
// generated from the declarations and RunConfig{}.
std::string runSettingsMarkdown();

}  // namespace gapf::pipeline
