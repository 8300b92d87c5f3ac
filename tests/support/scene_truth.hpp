#pragma once
// Ground truth of a rendered sequence (tools/scene obstacles.json) as planning primitives, by id.
#include "gapf/common/obstacle_class.hpp"
#include "gapf/common/obstacle.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace gapf::testing {

inline std::map<std::string, planning::Obstacle> sceneGroundTruth(const std::filesystem::path& seq) {
  std::ifstream in(seq / "obstacles.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  std::map<std::string, planning::Obstacle> out;
  for (const auto& j : gt.is_array() ? gt : gt.at("obstacles")) {
    planning::Obstacle o;
    o.id = j.at("id");
    const std::string shape = j.at("shape");
    o.shape = shape == "sphere" ? planning::Shape::Sphere : shape == "column" ? planning::Shape::Column : planning::Shape::Box;
    o.cls = *parseObstacleClass(j.at("cls").get<std::string>());
    const auto p = j.at("p").get<std::vector<double>>();
    o.p_W = Vec3(p[0], p[1], p[2]);
    if (j.contains("radius") && !j["radius"].is_null()) o.radius = j["radius"];
    if (j.contains("height") && !j["height"].is_null()) o.height = j["height"];
    if (j.contains("half_extents") && !j["half_extents"].is_null()) {
      const auto h = j["half_extents"].get<std::vector<double>>();
      o.half_extents = Vec3(h[0], h[1], h[2]);
    }
    out[o.id] = o;
  }
  return out;
}

}  // namespace gapf::testing
