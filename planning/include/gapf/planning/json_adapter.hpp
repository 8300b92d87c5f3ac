#pragma once
// The one JSON adapter of the planning module: scenario files in, path documents out.
// Algorithms never see JSON.
#include "gapf/common/input_error.hpp"
#include "gapf/planning/planner.hpp"
#include "gapf/planning/scenario.hpp"
#include "gapf/world/obstacle_json.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace gapf::planning {

inline constexpr const char* kScenarioFormat = "gapf.scenario";
inline constexpr int kScenarioVersion = 1;
inline constexpr const char* kPathFormat = "gapf.path";
inline constexpr int kPathVersion = 1;

// Every reader here throws gapf::InputError (input_error.hpp): file, JSON path as the field, and
// the problem, "<file>: <json path>: <problem>".
Scenario loadScenario(const std::filesystem::path& file);
// `base_dir` resolves a relative map file; `source` names the input in messages.
Scenario parseScenario(const nlohmann::json& j, const std::filesystem::path& base_dir, const std::string& source);

// Parses one planner section, e.g. {"step": 0.2, "k_att": 15} into the matching config; unknown
// keys are errors (a typo must not be silently ignored).
void applyPlannerJson(const nlohmann::json& j, const std::string& where, PlannerConfigs& configs);
nlohmann::json plannerConfigJson(const std::string& planner, const PlannerConfigs& configs);

// The obstacle's form, shared with mapping's obstacles.json (gapf/world/obstacle_json.hpp).
using world::obstacleJson;
using world::toJson;

// The planning part of a path document (schema "gapf.path" v1, planning/README.md): status,
// waypoints with their stage, length, clearance, statistics. Callers add the context fields
// (scenario or sequence, start/goal, planner parameters, obstacles).
nlohmann::json planResultJson(const PlanResult& result, bool include_tree = false);

}  // namespace gapf::planning
