#pragma once
// The one builder of path documents ("gapf.path" v1) for `gapf plan` and `gapf run`: the fields
// both write, in one place. Each command adds its own fields (scenario; sequence, model, camera,
// telemetry, ...) to what this returns.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planner.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace gapf::pipeline {

struct PathDocumentParts {
  std::string planner;                      // the planner's name
  const planning::PlannerConfigs* configs;  // its parameters are written from these
  std::uint64_t seed = 0;
  double safety_radius_m = 0.0;
  nlohmann::json start, goal;  // {"enu": [..]} (+ "wgs84" where there is a geodetic frame)
  double straight_line_m = 0.0;
  const planning::PlanResult* result;
  bool tree = false;     // write the RRT tree too
  bool timings = true;   // false: seconds left out, so that reruns are byte-identical
};

// format, version, generator, planner, seed, safety_radius_m, start, goal, straight_line_m and the
// plan result (status, path, statistics, ...).
nlohmann::json pathDocument(const PathDocumentParts& parts);

}  // namespace gapf::pipeline
