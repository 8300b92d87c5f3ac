#pragma once
// Ground truth of a rendered sequence (tools/scene obstacles.json) as planning primitives, by id,
// through the format's one reader (gapf::scene::truthObstaclesFromJson, beside its writer).
// Tests that include it link gapf_scene.
#include "gapf/common/obstacle.hpp"
#include "gapf/scene/formats.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace gapf::testing {

inline std::map<std::string, gapf::Obstacle> sceneGroundTruth(const std::filesystem::path& seq) {
  const std::filesystem::path file = seq / "obstacles.json";
  std::ifstream in(file);
  std::map<std::string, gapf::Obstacle> out;
  for (auto& o : scene::truthObstaclesFromJson(nlohmann::json::parse(in), file.string())) out[o.id] = o;
  return out;
}

}  // namespace gapf::testing
