#pragma once
// The four obstacle classes of the paper (Eq. 6) and the adaptive threat distance (Eq. 7).
// Shared by detect (class maps), mapping (fused obstacles) and planning (repulsion).
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace gapf {

// Eq. 6: Tree is non-rigid; Pole, Sign and Building are rigid. Everything else is discarded
// before it reaches this type.
enum class ObstacleClass { Tree = 0, Pole = 1, Sign = 2, Building = 3 };
inline constexpr std::array<ObstacleClass, 4> kAllObstacleClasses{
    ObstacleClass::Tree, ObstacleClass::Pole, ObstacleClass::Sign, ObstacleClass::Building};

// "tree", "pole", "sign", "building".
std::string_view toString(ObstacleClass c);
// Case-insensitive inverse of toString; std::nullopt for anything else.
std::optional<ObstacleClass> parseObstacleClass(std::string_view name);

struct ThreatConfig {
  double rho0 = 1.0;  // base threat distance [m] (Table 3)
  // eta_k per class, indexed by ObstacleClass: Tree 1.5, Pole 1.3, Sign 1.2, Building 1.0.
  std::array<double, 4> eta{1.5, 1.3, 1.2, 1.0};
  // tau is clamped to [tau_floor, 1] so that rho stays finite for a near-zero confidence.
  double tau_floor = 0.05;
};

// Eq. 7: rho_i = rho0 * eta_k / tau_i. Lower confidence -> larger threat distance.
double threatDistance(ObstacleClass c, double confidence, const ThreatConfig& cfg = {});

}  // namespace gapf
