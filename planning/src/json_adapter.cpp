#include "gapf/planning/json_adapter.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"

#include <cmath>
#include <functional>
#include <set>

namespace gapf::planning {
namespace {

using nlohmann::json;

// Reads fields of one JSON object, naming the full path of any bad field.
class Fields {
 public:
  Fields(const json& j, std::string where, std::string source) : j_(j), where_(std::move(where)), source_(std::move(source)) {
    if (!j_.is_object()) fail("", "must be an object");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError(why, {source_, 0, path(key)});
  }
  std::string path(const std::string& key) const {
    if (key.empty()) return where_.empty() ? "(top level)" : where_;
    return where_.empty() ? key : where_ + "." + key;
  }
  bool has(const std::string& key) const { return j_.contains(key); }
  const json& raw(const std::string& key) const {
    seen_.insert(key);
    if (!j_.contains(key)) fail(key, "is missing");
    return j_.at(key);
  }

  double number(const std::string& key) const {
    const json& v = raw(key);
    if (!v.is_number()) fail(key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite");
    return d;
  }
  double number(const std::string& key, double fallback) const { return has(key) ? number(key) : fallback; }
  double positive(const std::string& key, double fallback) const {
    const double d = number(key, fallback);
    if (!(d > 0.0)) fail(key, "must be > 0");
    return d;
  }
  std::uint64_t count(const std::string& key, std::uint64_t fallback) const {
    if (!has(key)) return fallback;
    const json& v = raw(key);
    if (!v.is_number_integer() || v.get<long long>() < 0) fail(key, "must be a non-negative integer");
    return v.get<std::uint64_t>();
  }
  bool boolean(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    const json& v = raw(key);
    if (!v.is_boolean()) fail(key, "must be true or false");
    return v.get<bool>();
  }
  std::string string(const std::string& key) const {
    const json& v = raw(key);
    if (!v.is_string()) fail(key, "must be a string");
    return v.get<std::string>();
  }
  std::string string(const std::string& key, const std::string& fallback) const { return has(key) ? string(key) : fallback; }
  Vec3 vec3(const std::string& key) const {
    const json& v = raw(key);
    if (!v.is_array() || v.size() != 3) fail(key, "must be an array of 3 numbers");
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(key, "must be an array of 3 numbers");
      out[i] = v[i].get<double>();
    }
    if (!out.allFinite()) fail(key, "must be finite");
    return out;
  }
  Fields object(const std::string& key) const { return Fields(raw(key), path(key), source_); }

  // Unknown keys are errors: a misspelt parameter must not silently fall back to its default.
  void rejectUnknown() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) fail(it.key(), "is not a known field");
  }

 private:
  const json& j_;
  std::string where_;
  std::string source_;
  mutable std::set<std::string> seen_;
};

Obstacle readObstacle(const Fields& f, size_t index) {
  Obstacle o;
  o.id = f.string("id", "o" + std::to_string(index + 1));
  const std::string shape = f.string("shape");
  const std::string cls = f.string("class");
  const auto parsed = parseObstacleClass(cls);
  if (!parsed) f.fail("class", "'" + cls + "' is not one of tree, pole, sign, building");
  o.cls = *parsed;
  o.confidence = f.number("conf", 1.0);
  if (!(o.confidence > 0.0 && o.confidence <= 1.0)) f.fail("conf", "must be in (0, 1]");
  if (shape == "sphere") {
    o.shape = Shape::Sphere;
    o.p_W = f.vec3("center");
    o.radius = f.positive("r", 0.0);
  } else if (shape == "column") {
    o.shape = Shape::Column;
    o.p_W = f.vec3("base");
    o.radius = f.positive("r", 0.0);
    o.height = f.positive("h", 0.0);
  } else if (shape == "box") {
    o.shape = Shape::Box;
    o.p_W = f.vec3("center");
    o.half_extents = 0.5 * f.vec3("size");
    if (!(o.half_extents.array() > 0.0).all()) f.fail("size", "must be three positive numbers");
  } else {
    f.fail("shape", "'" + shape + "' is not one of sphere, column, box");
  }
  f.rejectUnknown();
  return o;
}

}  // namespace

void applyPlannerJson(const json& j, const std::string& where, PlannerConfigs& configs) {
  const Fields f(j, where, "planner");
  for (const PlannerEntry& e : plannerTable()) {
    if (!f.has(e.name)) continue;
    // The section's declared parameters, then its "post" object (path post-processing).
    JsonParamReader r(f.raw(e.name), "planner", f.path(e.name));
    e.params(r, configs);
    if (f.has(e.name) && f.raw(e.name).contains("post"))
      readParams(f.raw(e.name).at("post"), "planner", f.path(e.name) + ".post", configs.post.*e.post);
    r.rejectUnknown({"post"});
  }
  f.rejectUnknown();
}

json plannerConfigJson(const std::string& planner, const PlannerConfigs& c) {
  const PlannerEntry* e = findPlanner(planner);
  if (e == nullptr) return json::object();
  PlannerConfigs copy = c;  // the visitor interface is non-const (the reader writes through it)
  JsonParamWriter w;
  e->params(w, copy);
  json j = w.take();
  j["post"] = writeParams(copy.post.*e->post);
  return j;
}

Scenario parseScenario(const json& j, const std::filesystem::path& base_dir, const std::string& source) {
  const Fields f(j, "", source);
  const std::string format = f.string("format", kScenarioFormat);
  if (format != kScenarioFormat) f.fail("format", "must be \"" + std::string(kScenarioFormat) + "\"");
  const auto version = f.count("version", kScenarioVersion);
  if (version != static_cast<std::uint64_t>(kScenarioVersion))
    f.fail("version", "version " + std::to_string(version) + " is not supported (this gapf reads version 1)");
  f.string("description", "");

  Scenario s;
  s.name = f.string("name", std::filesystem::path(source).stem().string());
  const Fields b = f.object("bounds");
  s.bounds = {b.vec3("min"), b.vec3("max")};
  b.rejectUnknown();
  if (!(s.bounds.max.array() > s.bounds.min.array()).all()) f.fail("bounds", "max must exceed min on every axis");
  s.start_W = f.vec3("start");
  s.goal_W = f.vec3("goal");
  s.safety_radius = f.number("safety_radius", s.safety_radius);
  if (s.safety_radius < 0.0) f.fail("safety_radius", "must be >= 0");
  s.seed = f.count("seed", s.seed);
  s.planner = f.string("planner", s.planner);

  if (f.has("threat")) {
    const Fields t = f.object("threat");
    s.threat.rho0 = t.positive("rho0", s.threat.rho0);
    s.threat.tau_floor = t.positive("tau_floor", s.threat.tau_floor);
    if (t.has("eta")) {
      const Fields e = t.object("eta");
      for (ObstacleClass c : kAllObstacleClasses)
        s.threat.eta[static_cast<size_t>(c)] = e.positive(std::string(toString(c)), s.threat.eta[static_cast<size_t>(c)]);
      e.rejectUnknown();
    }
    t.rejectUnknown();
  }

  if (f.has("obstacles")) {
    const json& list = f.raw("obstacles");
    if (!list.is_array()) f.fail("obstacles", "must be an array");
    for (size_t i = 0; i < list.size(); ++i)
      s.obstacles.push_back(readObstacle(Fields(list[i], "obstacles[" + std::to_string(i) + "]", source), i));
  }
  if (f.has("map")) {
    const Fields m = f.object("map");
    MapSource map;
    map.file = m.string("file");
    if (map.file.is_relative()) map.file = base_dir / map.file;
    map.resolution = m.positive("resolution", map.resolution);
    const std::string cls = m.string("class", "building");
    const auto parsed = parseObstacleClass(cls);
    if (!parsed) m.fail("class", "'" + cls + "' is not one of tree, pole, sign, building");
    map.cls = *parsed;
    map.confidence = m.number("conf", 1.0);
    if (!(map.confidence > 0.0 && map.confidence <= 1.0)) m.fail("conf", "must be in (0, 1]");
    m.rejectUnknown();
    if (!s.obstacles.empty()) f.fail("map", "give either obstacles or a map, not both");
    s.map = map;
  }
  if (f.has("planners")) applyPlannerJson(f.raw("planners"), "planners", s.planners);
  if (f.has("stop")) {
    const Fields st = f.object("stop");
    s.stop.time_limit_s = st.positive("time_limit_s", s.stop.time_limit_s);
    s.stop.max_iterations = st.count("max_iterations", s.stop.max_iterations);
    st.rejectUnknown();
  }
  f.rejectUnknown();
  return s;
}

Scenario loadScenario(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw InputError("no such scenario file", {file.string(), 0, ""});
  json j;
  try {
    j = json::parse(readFile(file));
  } catch (const json::parse_error& e) {
    throw InputError(std::string("not valid JSON: ") + e.what(), {file.string(), 0, ""});
  }
  return parseScenario(j, file.parent_path(), file.string());
}

json planResultJson(const PlanResult& r, bool include_tree) {
  json waypoints = json::array();
  for (const Waypoint& w : r.path)
    waypoints.push_back({{"enu", toJson(w.p_W)}, {"stage", toString(w.stage)}, {"shortcut", w.shortcut}});
  json metres = json::object();
  for (const auto& [stage, m] : metresByStage(r.path)) metres[std::string(toString(stage))] = m;
  json times = json::object();
  for (const StageTime& t : r.stats.stage_times) times[t.stage] = t.seconds;
  json j = {{"status", toString(r.status)},
            {"partial", r.status != PlanStatus::Exact},
            {"message", r.message},
            {"length_m", r.length},
            {"min_clearance_m", r.min_clearance},
            {"waypoints", waypoints},
            {"statistics",
             {{"iterations", r.stats.iterations},
              {"local_minimum_escapes", r.stats.local_minimum_escapes},
              {"direction_corrections", r.stats.direction_corrections},
              {"rejected_samples", r.stats.rejected_samples},
              {"fallback_used", r.stats.fallback_used},
              {"metres_by_stage", metres},
              {"global_candidates", r.stats.global_candidates},
              {"stage_seconds", times},
              {"total_seconds", r.stats.total_seconds},
              {"tree_nodes", r.tree.nodes_W.size()}}}};
  if (include_tree) {
    json nodes = json::array();
    for (size_t i = 0; i < r.tree.nodes_W.size(); ++i) nodes.push_back({{"enu", toJson(r.tree.nodes_W[i])}, {"parent", r.tree.parent[i]}});
    j["tree"] = nodes;
  }
  return j;
}

StopCondition StopConfig::make() const {
  return StopCondition::after(std::chrono::duration<double>(time_limit_s), max_iterations);
}

}  // namespace gapf::planning
