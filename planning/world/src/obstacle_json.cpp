#include "gapf/world/obstacle_json.hpp"

#include "gapf/common/obstacle_class.hpp"

namespace gapf::world {

using nlohmann::json;

json toJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json obstacleJson(const Obstacle& o, double threat_distance) {
  json j = {{"id", o.id}, {"shape", toString(o.shape)}, {"class", toString(o.cls)}, {"conf", o.confidence},
            {"threat_distance", threat_distance}};
  switch (o.shape) {
    case Shape::Sphere: j["center"] = toJson(o.p_W); j["r"] = o.radius; break;
    case Shape::Column: j["base"] = toJson(o.p_W); j["r"] = o.radius; j["h"] = o.height; break;
    case Shape::Box: j["center"] = toJson(o.p_W); j["size"] = toJson(2.0 * o.half_extents); break;
  }
  return j;
}

}  // namespace gapf::world
