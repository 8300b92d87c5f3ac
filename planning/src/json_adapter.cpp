#include "gapf/planning/json_adapter.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/planning/path_processing.hpp"

#include <cmath>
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
    throw ScenarioError(source_ + ": " + path(key) + ": " + why);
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

void readPotential(const Fields& f, PotentialConfig& c) {
  c.k_att = f.positive("k_att", c.k_att);
  c.k_rep = f.positive("k_rep", c.k_rep);
  c.c = f.positive("c", c.c);
  c.min_distance = f.positive("min_distance", c.min_distance);
  c.goal_weighting = f.boolean("goal_weighting", c.goal_weighting);
}

void readApf(const Fields& f, ApfConfig& c) {
  readPotential(f, c.potential);
  c.step = f.positive("step", c.step);
  c.goal_tolerance = f.positive("goal_tolerance", c.goal_tolerance);
  c.max_steps = f.count("max_steps", c.max_steps);
  c.min_force = f.positive("min_force", c.min_force);
  c.stall_window = static_cast<int>(f.count("stall_window", static_cast<std::uint64_t>(c.stall_window)));
  c.stall_fraction = f.positive("stall_fraction", c.stall_fraction);
  c.direction_weighting = f.boolean("direction_weighting", c.direction_weighting);
  c.angle_small = f.positive("angle_small", c.angle_small);
  c.angle_large = f.positive("angle_large", c.angle_large);
  c.m_small = f.positive("m_small", c.m_small);
  c.m_medium = f.positive("m_medium", c.m_medium);
  c.m_large = f.positive("m_large", c.m_large);
  c.weighting_off_within = f.number("weighting_off_within", c.weighting_off_within);
  f.rejectUnknown();
}

void readRrt(const Fields& f, RrtConfig& c) {
  c.step = f.positive("step", c.step);
  c.goal_bias = f.number("goal_bias", c.goal_bias);
  if (c.goal_bias < 0.0 || c.goal_bias > 1.0) f.fail("goal_bias", "must be in [0, 1]");
  c.max_nodes = f.count("max_nodes", c.max_nodes);
  c.potential_guided = f.boolean("potential_guided", c.potential_guided);
  c.max_rejections = static_cast<int>(f.count("max_rejections", static_cast<std::uint64_t>(c.max_rejections)));
  readPotential(f, c.potential);
  f.rejectUnknown();
}

// The "post" object of a planner section (path_processing.hpp).
void readPost(const Fields& section, PathProcessingConfig& c) {
  if (!section.has("post")) return;
  const Fields f = section.object("post");
  c.shortcut = f.boolean("shortcut", c.shortcut);
  c.smooth = f.boolean("smooth", c.smooth);
  c.densify_spacing = f.positive("densify_spacing", c.densify_spacing);
  c.shortcut_rounds = static_cast<int>(f.count("shortcut_rounds", static_cast<std::uint64_t>(c.shortcut_rounds)));
  if (c.shortcut_rounds < 1) f.fail("shortcut_rounds", "must be >= 1");
  c.relax_iterations = static_cast<int>(f.count("relax_iterations", static_cast<std::uint64_t>(c.relax_iterations)));
  c.smooth_iterations = static_cast<int>(f.count("smooth_iterations", static_cast<std::uint64_t>(c.smooth_iterations)));
  c.min_corner_angle = f.number("min_corner_angle", c.min_corner_angle);
  if (c.min_corner_angle < 0.0) f.fail("min_corner_angle", "must be >= 0");
  c.clearance_margin = f.number("clearance_margin", c.clearance_margin);
  if (c.clearance_margin < 0.0) f.fail("clearance_margin", "must be >= 0");
  f.rejectUnknown();
}

// A [min, max] pair of positive numbers, e.g. "k_att_range": [1, 30].
void readRange(const Fields& f, const std::string& key, double& lo, double& hi) {
  if (!f.has(key)) return;
  const json& v = f.raw(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) f.fail(key, "must be [min, max]");
  const double a = v[0].get<double>(), b = v[1].get<double>();
  if (!(std::isfinite(a) && std::isfinite(b) && a > 0.0 && b >= a)) f.fail(key, "must satisfy 0 < min <= max");
  lo = a;
  hi = b;
}

void readApfPso(const Fields& f, ApfPsoConfig& c) {
  c.particles = static_cast<int>(f.count("particles", static_cast<std::uint64_t>(c.particles)));
  if (c.particles < 1) f.fail("particles", "must be >= 1");
  c.iterations = static_cast<int>(f.count("iterations", static_cast<std::uint64_t>(c.iterations)));
  c.inertia = f.number("inertia", c.inertia);
  c.cognitive = f.number("cognitive", c.cognitive);
  c.social = f.number("social", c.social);
  readRange(f, "k_att_range", c.k_att_min, c.k_att_max);
  readRange(f, "k_rep_range", c.k_rep_min, c.k_rep_max);
  readRange(f, "rho_scale_range", c.rho_scale_min, c.rho_scale_max);
  c.smoothness_weight = f.number("smoothness_weight", c.smoothness_weight);
  if (c.smoothness_weight < 0.0) f.fail("smoothness_weight", "must be >= 0");
  c.failure_penalty = f.positive("failure_penalty", c.failure_penalty);
  if (f.has("apf")) readApf(f.object("apf"), c.apf);
  f.rejectUnknown();
}

void readModRrtStar(const Fields& f, ModRrtStarConfig& c) {
  c.step = f.positive("step", c.step);
  c.goal_bias = f.number("goal_bias", c.goal_bias);
  if (c.goal_bias < 0.0 || c.goal_bias > 1.0) f.fail("goal_bias", "must be in [0, 1]");
  c.max_nodes = f.count("max_nodes", c.max_nodes);
  c.rewire_radius = f.positive("rewire_radius", c.rewire_radius);
  c.goal_radius = f.positive("goal_radius", c.goal_radius);
  c.extra_iterations_factor = f.number("extra_iterations_factor", c.extra_iterations_factor);
  if (c.extra_iterations_factor < 0.0) f.fail("extra_iterations_factor", "must be >= 0");
  c.min_extra_iterations = f.count("min_extra_iterations", c.min_extra_iterations);
  c.length_weight = f.number("length_weight", c.length_weight);
  if (c.length_weight < 0.0 || c.length_weight > 1.0) f.fail("length_weight", "must be in [0, 1]");
  c.shortcut = f.boolean("shortcut", c.shortcut);
  f.rejectUnknown();
}

json postJson(const PathProcessingConfig& c) {
  return {{"shortcut", c.shortcut}, {"smooth", c.smooth}, {"densify_spacing", c.densify_spacing},
          {"shortcut_rounds", c.shortcut_rounds}, {"relax_iterations", c.relax_iterations}, {"smooth_iterations", c.smooth_iterations},
          {"min_corner_angle", c.min_corner_angle}, {"clearance_margin", c.clearance_margin}};
}

json potentialJson(const PotentialConfig& c) {
  return {{"k_att", c.k_att}, {"k_rep", c.k_rep}, {"c", c.c}, {"min_distance", c.min_distance}, {"goal_weighting", c.goal_weighting}};
}

json apfJson(const ApfConfig& c) {
  json j = potentialJson(c.potential);
  j.update({{"step", c.step}, {"goal_tolerance", c.goal_tolerance}, {"max_steps", c.max_steps}, {"min_force", c.min_force},
            {"stall_window", c.stall_window}, {"stall_fraction", c.stall_fraction},
            {"direction_weighting", c.direction_weighting}, {"angle_small", c.angle_small},
            {"angle_large", c.angle_large}, {"m_small", c.m_small}, {"m_medium", c.m_medium}, {"m_large", c.m_large},
            {"weighting_off_within", c.weighting_off_within}});
  return j;
}

json rrtJson(const RrtConfig& c) {
  json j = potentialJson(c.potential);
  j.update({{"step", c.step}, {"goal_bias", c.goal_bias}, {"max_nodes", c.max_nodes},
            {"potential_guided", c.potential_guided}, {"max_rejections", c.max_rejections}});
  return j;
}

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
  // Each planner section may hold a "post" object (path post-processing), read before the
  // section's own fields so that its rejectUnknown() knows it.
  auto section = [&](const char* key, auto read, auto& config) {
    if (!f.has(key)) return;
    const Fields s = f.object(key);
    readPost(s, pathProcessingFor(key, configs.post));
    read(s, config);
  };
  section("apf", readApf, configs.apf);
  section("iapf", readApf, configs.iapf);
  section("rrt", readRrt, configs.rrt);
  section("irrt", readRrt, configs.irrt);
  section("apf_pso", readApfPso, configs.apf_pso);
  section("mod_rrt_star", readModRrtStar, configs.mod_rrt_star);
  if (f.has("gapf")) {
    const Fields g = f.object("gapf");
    readPost(g, configs.post.gapf);
    configs.gapf.subgoal_spacing = g.positive("subgoal_spacing", configs.gapf.subgoal_spacing);
    configs.gapf.subgoal_lookahead = g.positive("subgoal_lookahead", configs.gapf.subgoal_lookahead);
    configs.gapf.global = g.string("global", configs.gapf.global);
    if (configs.gapf.global != "connect" && configs.gapf.global != "irrt")
      g.fail("global", "'" + configs.gapf.global + "' is not one of connect, irrt");
    configs.gapf.fallback = g.boolean("fallback", configs.gapf.fallback);
    if (g.has("connect")) {
      const Fields c = g.object("connect");
      ConnectConfig& cc = configs.gapf.connect;
      cc.range = c.number("range", cc.range);
      if (cc.range < 0.0) c.fail("range", "must be >= 0 (0: 20% of the bounds' longest side)");
      cc.min_step = c.positive("min_step", cc.min_step);
      cc.short_step = c.number("short_step", cc.short_step);
      if (cc.short_step < 0.0) c.fail("short_step", "must be >= 0 (0: off)");
      cc.clearance_retry = c.boolean("clearance_retry", cc.clearance_retry);
      cc.max_rejections = static_cast<int>(c.count("max_rejections", static_cast<std::uint64_t>(cc.max_rejections)));
      cc.candidates = static_cast<int>(c.count("candidates", static_cast<std::uint64_t>(cc.candidates)));
      if (cc.candidates < 1) c.fail("candidates", "must be >= 1");
      cc.extra_iterations_factor = c.number("extra_iterations_factor", cc.extra_iterations_factor);
      if (cc.extra_iterations_factor < 0.0) c.fail("extra_iterations_factor", "must be >= 0");
      cc.extra_candidates_max_iterations = c.count("extra_candidates_max_iterations", cc.extra_candidates_max_iterations);
      cc.max_nodes = c.count("max_nodes", cc.max_nodes);
      readPotential(c, cc.potential);
      c.rejectUnknown();
    }
    if (g.has("irrt")) readRrt(g.object("irrt"), configs.gapf.irrt);
    if (g.has("iapf")) readApf(g.object("iapf"), configs.gapf.iapf);
    g.rejectUnknown();
  }
}

json plannerConfigJson(const std::string& planner, const PlannerConfigs& c) {
  json j = json::object();
  if (planner == "apf") j = apfJson(c.apf);
  else if (planner == "iapf") j = apfJson(c.iapf);
  else if (planner == "rrt") j = rrtJson(c.rrt);
  else if (planner == "irrt") j = rrtJson(c.irrt);
  else if (planner == "gapf")
    j = {{"global", c.gapf.global},
         {"connect", [&] {
            const ConnectConfig& cc = c.gapf.connect;
            json k = potentialJson(cc.potential);
            k.update({{"range", cc.range}, {"short_step", cc.short_step}, {"clearance_retry", cc.clearance_retry}, {"min_step", cc.min_step}, {"max_rejections", cc.max_rejections},
                      {"candidates", cc.candidates}, {"extra_iterations_factor", cc.extra_iterations_factor},
                      {"extra_candidates_max_iterations", cc.extra_candidates_max_iterations}, {"max_nodes", cc.max_nodes}});
            return k;
          }()},
         {"fallback", c.gapf.fallback},
         {"subgoal_spacing", c.gapf.subgoal_spacing}, {"subgoal_lookahead", c.gapf.subgoal_lookahead}, {"irrt", rrtJson(c.gapf.irrt)}, {"iapf", apfJson(c.gapf.iapf)}};
  else if (planner == "apf_pso") {
    const ApfPsoConfig& p = c.apf_pso;
    j = {{"particles", p.particles}, {"iterations", p.iterations}, {"inertia", p.inertia}, {"cognitive", p.cognitive},
         {"social", p.social}, {"k_att_range", {p.k_att_min, p.k_att_max}}, {"k_rep_range", {p.k_rep_min, p.k_rep_max}},
         {"rho_scale_range", {p.rho_scale_min, p.rho_scale_max}}, {"smoothness_weight", p.smoothness_weight},
         {"failure_penalty", p.failure_penalty}, {"apf", apfJson(p.apf)}};
  } else if (planner == "mod_rrt_star") {
    const ModRrtStarConfig& m = c.mod_rrt_star;
    j = {{"step", m.step}, {"goal_bias", m.goal_bias}, {"max_nodes", m.max_nodes}, {"rewire_radius", m.rewire_radius},
         {"goal_radius", m.goal_radius}, {"extra_iterations_factor", m.extra_iterations_factor},
         {"min_extra_iterations", m.min_extra_iterations}, {"length_weight", m.length_weight}, {"shortcut", m.shortcut}};
  } else {
    return j;
  }
  j["post"] = postJson(pathProcessingFor(planner, c.post));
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
  if (!std::filesystem::exists(file)) throw ScenarioError(file.string() + ": no such scenario file");
  json j;
  try {
    j = json::parse(readFile(file));
  } catch (const json::parse_error& e) {
    throw ScenarioError(file.string() + ": not valid JSON: " + e.what());
  }
  return parseScenario(j, file.parent_path(), file.string());
}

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
