#include "gapf/common/obstacle_class.hpp"

#include <algorithm>
#include <cctype>

namespace gapf {

std::string_view toString(ObstacleClass c) {
  switch (c) {
    case ObstacleClass::Tree: return "tree";
    case ObstacleClass::Pole: return "pole";
    case ObstacleClass::Sign: return "sign";
    case ObstacleClass::Building: return "building";
  }
  return "unknown";
}

std::optional<ObstacleClass> parseObstacleClass(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  for (ObstacleClass c : kAllObstacleClasses) {
    if (lower == toString(c)) return c;
  }
  return std::nullopt;
}

double threatDistance(ObstacleClass c, double confidence, const ThreatConfig& cfg) {
  const double tau = std::clamp(confidence, cfg.tau_floor, 1.0);
  return cfg.rho0 * cfg.eta[static_cast<size_t>(c)] / tau;
}

}  // namespace gapf
