#pragma once
// JSON output of mapping results (src/json_adapter.cpp, the module's one JSON adapter).
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/uncertainty.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <vector>

namespace gapf::mapping {

// world::obstacleJson(obstacle, threat distance) plus "observations", "first_frame",
// "last_frame", "position_spread_m", "height_measured" and, when W has a geodetic origin,
// "wgs84": {"lat", "lon", "rel_alt"} of the obstacle's reference point p; "uncertainty":
// {"position_cov_m2": [[ee, en], [ne, nn]], "sigma_h_m", "sigma_v_m", "height_bounds_m": [lower,
// upper] (above the foot), "top_bounds_z_m": [lower, upper] (in W)} and, when given, "inflation":
// {"k", "horizontal_m", "top_raise_m", "reduced"} (README, "Uncertainty").
nlohmann::json fusedObstacleJson(const FusedObstacle& f, const std::optional<GeoFrame>& geo = std::nullopt,
                                 const Inflation* inflation = nullptr);
nlohmann::json fusedObstaclesJson(const std::vector<FusedObstacle>& fused,
                                  const std::optional<GeoFrame>& geo = std::nullopt,
                                  const std::vector<Inflation>* inflation = nullptr);

}  // namespace gapf::mapping
