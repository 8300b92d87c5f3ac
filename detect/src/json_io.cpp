// The JSON adapter of gapf::detect (class maps in, detection records out).
#include "gapf/common/input_error.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/detect/params.hpp"

#include "gapf/common/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace gapf::detect {

using nlohmann::json;

void readDetectorConfig(const json& j, const std::string& source, const std::string& path, DetectorConfig& config) {
  readParams(j, source, path, config);  // the declarations of params.cpp
}

json detectorConfigJson(const DetectorConfig& config) { return writeParams(config); }

ClassMap parseClassMapJson(std::string_view text, std::string_view source) {
  const std::string src(source);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError("class map " + src + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError("class map " + src + ": expected a JSON object at the top level");
  static const std::set<std::string> known{"format", "model", "notes", "classes"};
  for (const auto& [key, value] : j.items()) {
    if (!known.count(key)) {
      throw InputError("class map " + src + ": unknown key \"" + key +
                        "\" (expected format, model, notes, classes)");
    }
  }
  if (j.contains("format") && j["format"] != "gapf.class-map/1") {
    throw InputError("class map " + src + ": format " + j["format"].dump() + " is not \"gapf.class-map/1\"");
  }
  if (!j.contains("classes") || !j["classes"].is_object()) {
    throw InputError("class map " + src + ": missing object \"classes\" (model class name -> "
                      "tree|pole|sign|building|discard)");
  }
  ClassMap map;
  map.source = src;
  std::set<std::string> seen;
  for (const auto& [name, value] : j["classes"].items()) {
    if (!value.is_string()) {
      throw InputError("class map " + src + ": classes.\"" + name + "\" must be a string " +
                        "(tree|pole|sign|building|discard), got " + value.dump());
    }
    const std::string target = value.get<std::string>();
    std::optional<ObstacleClass> cls;
    if (ClassMap::normalise(target) != "discard") {
      cls = parseObstacleClass(ClassMap::normalise(target));
      if (!cls) {
        throw InputError("class map " + src + ": classes.\"" + name + "\" is \"" + target +
                          "\"; expected tree, pole, sign, building or discard");
      }
    }
    const std::string key = ClassMap::normalise(name);
    if (key.empty()) throw InputError("class map " + src + ": empty class name in \"classes\"");
    if (!seen.insert(key).second) {
      throw InputError("class map " + src + ": class \"" + name + "\" is listed twice (names compare "
                        "case-insensitively, with '_' and '-' as spaces)");
    }
    map.set(name, cls);
  }
  return map;
}

ClassMap loadClassMap(const std::filesystem::path& path) {
  const std::string text = readFile(path, "cannot read class map");
  return parseClassMapJson(text, path.string());
}

// Output documents keep their keys in the documented order.
using ojson = nlohmann::ordered_json;

std::string detectionsToJson(const FrameRecord& frame, const std::vector<Detection>& detections,
                             const ModelInfo& model, const DetectorConfig& config, int indent) {
  // Two decimals are 1/100 px: plenty for boxes and keeps the files small and diffable.
  auto r2 = [](double v) { return std::round(v * 100.0) / 100.0; };
  auto r4 = [](double v) { return std::round(v * 10000.0) / 10000.0; };
  ojson dets = ojson::array();
  for (const auto& d : detections) {
    dets.push_back({{"box_xyxy", {r2(d.box.x1), r2(d.box.y1), r2(d.box.x2), r2(d.box.y2)}},
                    {"score", r4(d.score)},
                    {"class_id", d.class_id},
                    {"class_name", d.class_name},
                    {"obstacle_class", d.obstacle_class ? ojson(std::string(toString(*d.obstacle_class))) : ojson()}});
  }
  ojson frame_j{{"index", frame.index}, {"source", frame.source}, {"width", frame.size.width},
               {"height", frame.size.height}};
  if (frame.video_frame >= 0) frame_j["video_frame"] = frame.video_frame;
  ojson j{{"format", "gapf.detections/1"},
         {"frame", frame_j},
         {"model",
          {{"path", model.path.string()},
           {"input_width", model.input_size.width},
           {"input_height", model.input_size.height},
           {"layout", toString(model.layout)}}},
         {"thresholds", {{"conf", r4(config.conf_threshold)}, {"iou", r4(config.iou_threshold)}}},
         {"detections", dets}};
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string summaryToJson(const std::vector<SummaryFrame>& frames, const std::vector<SkippedFrame>& skipped,
                          const ModelInfo& model, const DetectorConfig& config, const std::string& class_map) {
  ojson fr = ojson::array();
  for (const auto& f : frames) {
    ojson e{{"index", f.frame.index}, {"source", f.frame.source}, {"json", f.json_file},
           {"detections", f.detections}, {"discarded", f.discarded}};
    if (f.frame.video_frame >= 0) e["video_frame"] = f.frame.video_frame;
    if (!f.annotated_file.empty()) e["annotated"] = f.annotated_file;
    fr.push_back(e);
  }
  ojson sk = ojson::array();
  for (const auto& s : skipped) {
    ojson e{{"source", s.source}, {"reason", s.reason}};
    if (s.video_frame >= 0) e["video_frame"] = s.video_frame;
    sk.push_back(e);
  }
  ojson names = ojson::array();
  for (const auto& n : model.class_names) names.push_back(n);
  ojson j{{"format", "gapf.detect-summary/1"},
         {"model",
          {{"path", model.path.string()},
           {"input_width", model.input_size.width},
           {"input_height", model.input_size.height},
           {"layout", toString(model.layout)},
           {"decode_head_cut", model.cut},
           {"class_names", names}}},
         {"class_map", class_map.empty() ? ojson() : ojson(class_map)},
         {"thresholds", {{"conf", std::round(config.conf_threshold * 1e4) / 1e4},
                         {"iou", std::round(config.iou_threshold * 1e4) / 1e4}}},
         {"frames", fr},
         {"skipped", sk}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace gapf::detect
