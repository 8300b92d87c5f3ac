// The JSON adapter of the exporters: a path document ("gapf.path" v1) in. No other export file
// parses JSON input.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/planning/json_adapter.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace gapf::pipeline {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& why) {
  throw InputError(source + ": " + field + ": " + why);
}

double number(const json& j, const std::string& key, const std::string& where, const std::string& source) {
  if (!j.contains(key)) fail(source, where + key, "is missing");
  const json& v = j.at(key);
  if (!v.is_number()) fail(source, where + key, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(source, where + key, "must be finite");
  return d;
}

double numberOr(const json& j, const std::string& key, double fallback, const std::string& where,
                const std::string& source) {
  return j.contains(key) && !j.at(key).is_null() ? number(j, key, where, source) : fallback;
}

std::string stringOr(const json& j, const std::string& key, const std::string& fallback, const std::string& where,
                     const std::string& source) {
  if (!j.contains(key)) return fallback;
  if (!j.at(key).is_string()) fail(source, where + key, "must be a string");
  return j.at(key).get<std::string>();
}

Vec3 finiteVec3(const json& j, const std::string& key, const std::string& where, const std::string& source) {
  if (!j.contains(key)) fail(source, where + key, "is missing");
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) fail(source, where + key, "must be an array of three numbers");
  Vec3 p;
  for (int i = 0; i < 3; ++i) {
    if (!v[static_cast<size_t>(i)].is_number()) fail(source, where + key, "must be an array of three numbers");
    p[i] = v[static_cast<size_t>(i)].get<double>();
  }
  if (!p.allFinite()) fail(source, where + key, "must be finite");
  return p;
}

Vec3 vec3(const json& j, const std::string& key, const std::string& where, const std::string& source) {
  const Vec3 p = finiteVec3(j, key, where, source);
  // Beyond 10,000 km from the home point a coordinate is corrupt, and its WGS84 conversion would
  // overflow to a non-number ("Altitude": null in a .plan).
  if (p.cwiseAbs().maxCoeff() > 1e7) fail(source, where + key, "is out of range (a coordinate beyond 1e7 m)");
  return p;
}

GeoPoint geoPoint(const json& j, const std::string& where, const std::string& source) {
  if (!j.is_object()) fail(source, where, "must be an object {\"lat\", \"lon\", \"alt\"}");
  GeoPoint g{number(j, "lat", where + ".", source), number(j, "lon", where + ".", source),
             numberOr(j, "alt", 0.0, where + ".", source)};
  if (std::abs(g.lat) > 90.0) fail(source, where + ".lat", "must be in [-90, 90]");
  if (std::abs(g.lon) > 180.0) fail(source, where + ".lon", "must be in [-180, 180]");
  if (std::abs(g.alt) > 1e6) fail(source, where + ".alt", "must be in [-1e6, 1e6] m");
  return g;
}

std::vector<PathWaypoint> waypointList(const json& j, const std::string& key, const std::string& source) {
  std::vector<PathWaypoint> out;
  const json& list = j.at(key);
  if (!list.is_array()) fail(source, key, "must be an array");
  out.reserve(list.size());
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = key + "[" + std::to_string(i) + "].";
    if (!list[i].is_object()) fail(source, key + "[" + std::to_string(i) + "]", "must be an object");
    out.push_back({vec3(list[i], "enu", where, source), stringOr(list[i], "stage", "", where, source)});
  }
  return out;
}

PathObstacle obstacle(const json& j, size_t index, const std::string& source) {
  const std::string where = "obstacles[" + std::to_string(index) + "].";
  if (!j.is_object()) fail(source, "obstacles[" + std::to_string(index) + "]", "must be an object");
  PathObstacle po;
  gapf::Obstacle& o = po.obstacle;
  o.id = stringOr(j, "id", "o" + std::to_string(index + 1), where, source);
  const std::string cls = stringOr(j, "class", "", where, source);
  const auto parsed = parseObstacleClass(cls);
  if (!parsed) fail(source, where + "class", "'" + cls + "' is not one of tree, pole, sign, building");
  o.cls = *parsed;
  o.confidence = numberOr(j, "conf", 1.0, where, source);
  const std::string shape = stringOr(j, "shape", "", where, source);
  if (shape == "sphere") {
    o.shape = gapf::Shape::Sphere;
    o.p_W = vec3(j, "center", where, source);
    o.radius = number(j, "r", where, source);
  } else if (shape == "column") {
    o.shape = gapf::Shape::Column;
    o.p_W = vec3(j, "base", where, source);
    o.radius = number(j, "r", where, source);
    o.height = number(j, "h", where, source);
  } else if (shape == "box") {
    o.shape = gapf::Shape::Box;
    o.p_W = vec3(j, "center", where, source);
    o.half_extents = 0.5 * vec3(j, "size", where, source);
  } else {
    fail(source, where + "shape", "'" + shape + "' is not one of sphere, column, box");
  }
  try {
    gapf::validate(o);
  } catch (const std::exception& e) {  // planning's obstacle checks
    fail(source, "obstacles[" + std::to_string(index) + "]", e.what());
  }
  // Older documents may lack it; Eq. 7 with the default threat configuration then.
  po.threat_distance = j.contains("threat_distance") ? number(j, "threat_distance", where, source)
                                                     : threatDistance(o.cls, o.confidence);
  if (po.threat_distance < 0.0) fail(source, where + "threat_distance", "must be >= 0");
  return po;
}

}  // namespace

PathDocument parsePathDocument(const json& j, const std::string& source) {
  if (!j.is_object()) fail(source, "(top level)", "must be an object");
  const std::string format = stringOr(j, "format", "", "", source);
  if (format != planning::kPathFormat)
    fail(source, "format", "is '" + format + "', expected '" + std::string(planning::kPathFormat) + "'");
  if (!j.contains("version") || !j.at("version").is_number_integer() || j.at("version").get<int>() != planning::kPathVersion)
    fail(source, "version", "must be " + std::to_string(planning::kPathVersion));

  PathDocument doc;
  doc.source = source;
  doc.json = j;
  for (const char* key : {"scenario", "sequence"})
    if (j.contains(key) && j.at(key).is_object() && j.at(key).contains("name") && j.at(key).at("name").is_string())
      doc.name = j.at(key).at("name").get<std::string>();
  if (j.contains("planner") && j.at("planner").is_object())
    doc.planner = stringOr(j.at("planner"), "name", "", "planner.", source);
  doc.status = stringOr(j, "status", "", "", source);
  doc.safety_radius = numberOr(j, "safety_radius_m", doc.safety_radius, "", source);
  if (doc.safety_radius < 0.0) fail(source, "safety_radius_m", "must be >= 0");
  doc.length_m = numberOr(j, "length_m", 0.0, "", source);
  doc.min_clearance_m = numberOr(j, "min_clearance_m", 0.0, "", source);
  for (const char* key : {"start", "goal"}) {
    if (!j.contains(key)) continue;
    if (!j.at(key).is_object()) fail(source, key, "must be an object {\"enu\": [e, n, u]}");
    (std::string(key) == "start" ? doc.start_W : doc.goal_W) = vec3(j.at(key), "enu", std::string(key) + ".", source);
  }
  if (j.contains("home") && !j.at("home").is_null()) doc.home = geoPoint(j.at("home"), "home", source);
  if (j.contains("bounds")) {
    if (!j.at("bounds").is_object()) fail(source, "bounds", "must be an object {\"min\": [e, n, u], \"max\": [e, n, u]}");
    // Finite, but not held to the waypoints' 1e7 m: a world may be larger than any flight in it.
    const gapf::Aabb b{finiteVec3(j.at("bounds"), "min", "bounds.", source), finiteVec3(j.at("bounds"), "max", "bounds.", source)};
    if (!(b.max.array() >= b.min.array()).all()) fail(source, "bounds", "max must not be below min on any axis");
    doc.bounds = b;
  }

  if (!j.contains("waypoints")) fail(source, "waypoints", "is missing");
  doc.waypoints = waypointList(j, "waypoints", source);
  if (j.contains("global_path")) doc.global_path = waypointList(j, "global_path", source);
  if (j.contains("raw_path")) doc.raw_path = waypointList(j, "raw_path", source);

  if (j.contains("obstacles")) {
    const json& list = j.at("obstacles");
    if (!list.is_array()) fail(source, "obstacles", "must be an array");
    doc.has_obstacles = true;
    for (size_t i = 0; i < list.size(); ++i) doc.obstacles.push_back(obstacle(list[i], i, source));
  }
  if (j.contains("tree")) {
    const json& list = j.at("tree");
    if (!list.is_array()) fail(source, "tree", "must be an array");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string where = "tree[" + std::to_string(i) + "].";
      if (!list[i].is_object()) fail(source, "tree[" + std::to_string(i) + "]", "must be an object");
      PathTreeNode n{vec3(list[i], "enu", where, source), -1};
      if (list[i].contains("parent")) {
        const json& p = list[i].at("parent");
        if (!p.is_number_integer() || p.get<long long>() < -1 || p.get<long long>() >= static_cast<long long>(list.size()))
          fail(source, where + "parent", "must be -1 or the index of another node");
        n.parent = p.get<int>();
      }
      doc.tree.push_back(n);
    }
  }
  return doc;
}

PathDocument loadPathDocument(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw InputError(file.string() + ": no such path file");
  json j;
  try {
    j = json::parse(readFile(file));
  } catch (const json::parse_error& e) {
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
  return parsePathDocument(j, file.string());
}

void attachRawPath(PathDocument& doc, const PathDocument& raw) {
  if (raw.waypoints.empty()) throw InputError(raw.source + ": waypoints: the path has no waypoints");
  if (!doc.waypoints.empty() && ((raw.waypoints.front().p_W - doc.waypoints.front().p_W).norm() > 1e-6 ||
                                 (raw.waypoints.back().p_W - doc.waypoints.back().p_W).norm() > 1e-6))
    throw InputError(raw.source + ": its path does not start and end where " + doc.source + "'s does");
  doc.raw_path = raw.waypoints;
  doc.json["raw_path"] = raw.json.at("waypoints");
}

GeoPoint parseGeoPoint(std::string_view text, std::string_view what) {
  const std::vector<double> v = mapping::parseNumberList(text, what, 3, 3, "lat,lon,alt");
  if (std::abs(v[0]) > 90.0) throw InputError(std::string(what) + ": latitude must be in [-90, 90]");
  if (std::abs(v[1]) > 180.0) throw InputError(std::string(what) + ": longitude must be in [-180, 180]");
  if (std::abs(v[2]) > 1e6) throw InputError(std::string(what) + ": altitude must be in [-1e6, 1e6] m");
  return {v[0], v[1], v[2]};
}

}  // namespace gapf::pipeline
