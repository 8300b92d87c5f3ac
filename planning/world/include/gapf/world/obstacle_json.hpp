#pragma once
// One obstacle as JSON, the form that scenario files, path documents and gapf run's
// obstacles.json share (planning/README.md "Scenario files"): mapping writes it, planning reads
// and writes it, so it lives below both.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle.hpp"

#include <nlohmann/json.hpp>

namespace gapf::world {

nlohmann::json toJson(const Vec3& v);  // [x, y, z]
nlohmann::json obstacleJson(const Obstacle& o, double threat_distance);

}  // namespace gapf::world
