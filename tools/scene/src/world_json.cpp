// JSON adapter for SceneWorld: the only place that knows the world.json layout.
#include "gapf/scene/world_json.hpp"

#include "gapf/common/atomic_file.hpp"
#include "world_fields.hpp"

#include <stdexcept>

namespace gapf::scene {

using nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// Field access that names the field path on every failure.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::invalid_argument(source_ + ": " + path + ": " + what);
  }
  const json& field(const json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(join(path, key), "missing");
    return *it;
  }
  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }
  double number(const json& obj, const std::string& path, const char* key) const {
    const json& v = field(obj, path, key);
    if (!v.is_number()) fail(join(path, key), "expected a number");
    return v.get<double>();
  }
  double number(const json& obj, const std::string& path, const char* key, double fallback) const {
    return obj.contains(key) ? number(obj, path, key) : fallback;
  }
  std::uint64_t u64(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) return 0;
    const json& v = obj.at(key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
      fail(join(path, key), "expected a non-negative integer");
    return v.get<std::uint64_t>();
  }
  std::string string(const json& obj, const std::string& path, const char* key) const {
    const json& v = field(obj, path, key);
    if (!v.is_string()) fail(join(path, key), "expected a string");
    return v.get<std::string>();
  }
  Vec3 vec3(const json& obj, const std::string& path, const char* key) const {
    const json& v = field(obj, path, key);
    if (!v.is_array() || v.size() != 3) fail(join(path, key), "expected [x, y, z]");
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(join(path, key), "expected [x, y, z] numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }
  const json& array(const json& obj, const char* key) const {
    static const json empty = json::array();
    if (!obj.contains(key)) return empty;
    const json& v = obj.at(key);
    if (!v.is_array()) fail(key, "expected an array");
    return v;
  }

 private:
  std::string source_;
};

std::string at(const char* list, size_t i) { return std::string(list) + "[" + std::to_string(i) + "]"; }

struct FieldWriter {
  json j;
  void text(const char* key, const std::string& v) { j[key] = v; }
  void vec3(const char* key, const Vec3& v) { j[key] = vec(v); }
  void number(const char* key, double v, fields::Range) { j[key] = v; }
  void optionalNumber(const char* key, double v, double /*fallback*/, fields::Range) { j[key] = v; }
  void look(std::uint64_t v) { j["look"] = v; }
  void roof(RoofStyle r) { j["roof"] = r == RoofStyle::Gable ? "gable" : "flat"; }
};

struct FieldReader {
  const Reader& r;
  const json& obj;
  const std::string& path;
  void text(const char* key, std::string& v) const { v = r.string(obj, path, key); }
  void vec3(const char* key, Vec3& v) const { v = r.vec3(obj, path, key); }
  // Ranges are validate()'s, after reading (so that a generated world is checked the same way).
  void number(const char* key, double& v, fields::Range) const { v = r.number(obj, path, key); }
  void optionalNumber(const char* key, double& v, double fallback, fields::Range) const {
    v = r.number(obj, path, key, fallback);
  }
  void look(std::uint64_t& v) const { v = r.u64(obj, path, "look"); }
  void roof(RoofStyle& v) const {
    const std::string roof = obj.contains("roof") ? r.string(obj, path, "roof") : "flat";
    if (roof == "flat") v = RoofStyle::Flat;
    else if (roof == "gable") v = RoofStyle::Gable;
    else r.fail(path + ".roof", "expected \"flat\" or \"gable\", got \"" + roof + "\"");
  }
};

template <class T>
json listToJson(const std::vector<T>& list) {
  json out = json::array();
  for (T o : list) {  // a copy: fields::of takes the object mutably, for the reader
    FieldWriter w;
    fields::of(w, o);
    out.push_back(std::move(w.j));
  }
  return out;
}

template <class T>
void listFromJson(const Reader& r, const json& j, const char* key, std::vector<T>& out) {
  const json& list = r.array(j, key);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string p = at(key, i);
    T o;
    FieldReader f{r, list[i], p};
    fields::of(f, o);
    out.push_back(o);
  }
}

}  // namespace

json worldToJson(const SceneWorld& w) {
  json j;
  j["format"] = "gapf-scene-world";
  j["version"] = 1;
  j["seed"] = w.seed;
  j["ground_look"] = w.ground_look;
  j["area"] = {{"min", vec(w.area.min)}, {"max", vec(w.area.max)}};
  if (!w.ground_slope.isZero()) j["ground_slope"] = {w.ground_slope.x(), w.ground_slope.y()};  // flat worlds' files unchanged
  fields::eachList(w, [&](const auto& list, const char* key) { j[key] = listToJson(list); });
  j["roads"] = json::array();
  for (const auto& r : w.roads) {
    json pts = json::array();
    for (const auto& p : r.points_W) pts.push_back({p.x(), p.y()});
    j["roads"].push_back({{"points", pts}, {"width", r.width}, {"centre_line", r.centre_line}});
  }
  return j;
}

SceneWorld worldFromJson(const json& j, const std::string& source) {
  const Reader r(source);
  if (!j.is_object()) r.fail("(top level)", "expected an object");
  if (j.contains("format") && j.at("format") != "gapf-scene-world")
    r.fail("format", "expected \"gapf-scene-world\"");
  if (j.contains("version") && j.at("version") != 1) r.fail("version", "unsupported (expected 1)");
  SceneWorld w;
  w.seed = r.u64(j, "", "seed");
  w.ground_look = r.u64(j, "", "ground_look");
  const json& area = r.field(j, "", "area");
  w.area.min = r.vec3(area, "area", "min");
  w.area.max = r.vec3(area, "area", "max");
  if (j.contains("ground_slope")) {
    const json& s = j.at("ground_slope");
    if (!s.is_array() || s.size() != 2 || !s[0].is_number() || !s[1].is_number()) r.fail("ground_slope", "expected [dz/dx, dz/dy]");
    w.ground_slope = Eigen::Vector2d(s[0].get<double>(), s[1].get<double>());
  }
  fields::eachList(w, [&](auto& list, const char* key) { listFromJson(r, j, key, list); });
  const json& roads = r.array(j, "roads");
  for (size_t i = 0; i < roads.size(); ++i) {
    const std::string p = at("roads", i);
    Road road;
    road.width = r.number(roads[i], p, "width");
    const json& pts = r.field(roads[i], p, "points");
    if (!pts.is_array()) r.fail(p + ".points", "expected an array of [x, y]");
    for (size_t k = 0; k < pts.size(); ++k) {
      if (!pts[k].is_array() || pts[k].size() != 2 || !pts[k][0].is_number() || !pts[k][1].is_number())
        r.fail(p + ".points[" + std::to_string(k) + "]", "expected [x, y]");
      road.points_W.emplace_back(pts[k][0].get<double>(), pts[k][1].get<double>());
    }
    if (roads[i].contains("centre_line")) {
      if (!roads[i]["centre_line"].is_boolean()) r.fail(p + ".centre_line", "expected true or false");
      road.centre_line = roads[i]["centre_line"].get<bool>();
    }
    w.roads.push_back(road);
  }
  try {
    validate(w);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return w;
}

SceneWorld loadWorld(const std::filesystem::path& path) {
  const std::string text = readFile(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(path.string() + ": not valid JSON: " + e.what());
  }
  return worldFromJson(j, path.string());
}

void saveWorld(const std::filesystem::path& path, const SceneWorld& world) {
  writeFileAtomically(path, worldToJson(world).dump(1) + "\n");
}

}  // namespace gapf::scene
