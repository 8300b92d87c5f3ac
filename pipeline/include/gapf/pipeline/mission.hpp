#pragma once
// The mission file of `gapf run --mission` (README "Commands"): start, goal and an optional home.
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/run.hpp"

#include <optional>
#include <string>

namespace gapf::pipeline {

struct MissionFile {
  Endpoint start, goal;
  std::optional<mapping::HomePoint> home;
};

// Throws InputError naming the file and the field (range checks included).
MissionFile loadMissionFile(const std::string& file);

}  // namespace gapf::pipeline
