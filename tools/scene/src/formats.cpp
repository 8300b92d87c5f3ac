#include "gapf/scene/formats.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gapf::scene {

using nlohmann::json;

std::string yoloLabels(const std::vector<GtBox>& boxes, int width, int height) {
  std::string out;
  for (const auto& b : boxes) {
    const double x0 = std::clamp(b.box_px.x, 0.0, static_cast<double>(width));
    const double y0 = std::clamp(b.box_px.y, 0.0, static_cast<double>(height));
    const double x1 = std::clamp(b.box_px.x + b.box_px.width, 0.0, static_cast<double>(width));
    const double y1 = std::clamp(b.box_px.y + b.box_px.height, 0.0, static_cast<double>(height));
    if (x1 <= x0 || y1 <= y0) continue;
    out += fmt::format("{} {:.6f} {:.6f} {:.6f} {:.6f}\n", yoloClass(b.cls), 0.5 * (x0 + x1) / width,
                       0.5 * (y0 + y1) / height, (x1 - x0) / width, (y1 - y0) / height);
  }
  return out;
}

json boxToJson(const GtBox& b) {
  return {{"id", b.object_id},
          {"cls", std::string(toString(b.cls))},
          {"cls_index", yoloClass(b.cls)},
          {"box", {b.box_px.x, b.box_px.y, b.box_px.width, b.box_px.height}},
          {"visible_fraction", std::round(b.visible_fraction * 1e4) / 1e4},
          {"visible_pixels", b.visible_pixels}};
}

json truthObstaclesToJson(const std::vector<gapf::Obstacle>& obstacles) {
  json out = json::array();
  for (const auto& o : obstacles) {
    json j = {{"id", o.id},
              {"shape", std::string(gapf::toString(o.shape))},
              {"cls", std::string(toString(o.cls))},
              {"confidence", o.confidence},
              {"p", {o.p_W.x(), o.p_W.y(), o.p_W.z()}}};
    if (o.shape == gapf::Shape::Box) j["half_extents"] = {o.half_extents.x(), o.half_extents.y(), o.half_extents.z()};
    else j["radius"] = o.radius;
    if (o.shape == gapf::Shape::Column) j["height"] = o.height;
    out.push_back(j);
  }
  return out;
}

std::vector<gapf::Obstacle> truthObstaclesFromJson(const json& j, const std::string& source) {
  auto vec3 = [](const json& v) {
    const auto xyz = v.get<std::vector<double>>();
    if (xyz.size() != 3) throw std::invalid_argument("expected [x, y, z]");
    return Vec3(xyz[0], xyz[1], xyz[2]);
  };
  std::vector<gapf::Obstacle> out;
  try {
    for (const auto& e : j.is_array() ? j : j.at("obstacles")) {
      gapf::Obstacle o;
      o.id = e.at("id").get<std::string>();
      const std::string shape = e.at("shape").get<std::string>();
      if (shape == "sphere") o.shape = gapf::Shape::Sphere;
      else if (shape == "column") o.shape = gapf::Shape::Column;
      else if (shape == "box") o.shape = gapf::Shape::Box;
      else throw std::invalid_argument(o.id + ".shape: '" + shape + "' is not one of sphere, column, box");
      const std::string cls = e.at("cls").get<std::string>();
      const auto parsed = parseObstacleClass(cls);
      if (!parsed) throw std::invalid_argument(o.id + ".cls: '" + cls + "' is not an obstacle class");
      o.cls = *parsed;
      if (e.contains("confidence")) o.confidence = e["confidence"].get<double>();
      o.p_W = vec3(e.at("p"));
      if (e.contains("radius") && !e["radius"].is_null()) o.radius = e["radius"].get<double>();
      if (e.contains("height") && !e["height"].is_null()) o.height = e["height"].get<double>();
      if (e.contains("half_extents") && !e["half_extents"].is_null()) o.half_extents = vec3(e["half_extents"]);
      out.push_back(o);
    }
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return out;
}

json cameraToJson(const CameraIntrinsics& K) {
  return {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx},
          {"cy", K.cy},       {"distortion", K.distortion}};
}

CameraIntrinsics cameraFromJson(const json& j, const std::string& source) {
  auto num = [&](const char* key) {
    if (!j.is_object() || !j.contains(key) || !j.at(key).is_number())
      throw std::invalid_argument(source + ": " + key + ": expected a number");
    return j.at(key).get<double>();
  };
  CameraIntrinsics K;
  K.width = static_cast<int>(num("width"));
  K.height = static_cast<int>(num("height"));
  K.fx = num("fx");
  K.fy = num("fy");
  K.cx = num("cx");
  K.cy = num("cy");
  if (j.contains("distortion")) {
    const json& d = j.at("distortion");
    if (!d.is_array() || d.size() != 5)
      throw std::invalid_argument(source + ": distortion: expected 5 numbers k1 k2 p1 p2 k3");
    for (size_t i = 0; i < 5; ++i) {
      if (!d[i].is_number()) throw std::invalid_argument(source + ": distortion: expected numbers");
      K.distortion[i] = d[i].get<double>();
    }
  }
  try {
    K.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return K;
}

std::string srtBlock(int index, double t0_s, double t1_s, const std::string& datetime,
                     const GeoPoint& geo, double rel_alt, const PoseAngles& pose, double focal_len_mm) {
  auto stamp = [](double t) {
    const long ms = std::lround(t * 1000.0);
    return fmt::format("{:02d}:{:02d}:{:02d},{:03d}", ms / 3600000, (ms / 60000) % 60, (ms / 1000) % 60, ms % 1000);
  };
  const long diff = std::lround((t1_s - t0_s) * 1000.0);
  // Gimbal yaw in DJI SRTs is in (-180, 180].
  double yaw = std::fmod(pose.heading_deg, 360.0);
  if (yaw > 180.0) yaw -= 360.0;
  if (yaw <= -180.0) yaw += 360.0;
  return fmt::format(
      "{}\n{} --> {}\n<font size=\"28\">SrtCnt : {}, DiffTime : {}ms\n{}\n"
      "[iso : 100] [shutter : 1/1000.0] [fnum : 2.8] [ev : 0] [color_md : default] "
      "[focal_len : {:.2f}] [latitude: {:.6f}] [longitude: {:.6f}] [rel_alt: {:.3f} abs_alt: {:.3f}] "
      "[gb_yaw: {:.1f} gb_pitch: {:.1f} gb_roll: {:.1f}] </font>\n\n",
      index, stamp(t0_s), stamp(t1_s), index, diff, datetime, focal_len_mm, geo.lat, geo.lon, rel_alt,
      geo.alt, yaw, pose.pitch_deg, pose.roll_deg);
}

}  // namespace gapf::scene
