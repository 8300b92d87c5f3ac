#pragma once
// The JSON adapter of gapf::detect: class-map files in, per-frame detection records out. No other
// file of the module touches JSON.
#include "gapf/detect/class_map.hpp"
#include "gapf/detect/detector.hpp"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gapf::detect {

// Class-map file (detect/README.md):
//   {"format": "gapf.class-map/1", "model": "...", "notes": "...",
//    "classes": {"<model class name>": "tree"|"pole"|"sign"|"building"|"discard", ...}}
// Throws InputError naming the source and the offending key / JSON position.
ClassMap parseClassMapJson(std::string_view text, std::string_view source);
ClassMap loadClassMap(const std::filesystem::path& path);

// The detector's settings in a configuration file (the "detect" object of gapf run's and gapf
// detect's --config; keys, ranges: params.hpp): reads the keys present over `config` and rejects
// unknown ones. Errors are InputError(problem, {source, 0, "<path>.<key>"}).
void readDetectorConfig(const nlohmann::json& j, const std::string& source, const std::string& path, DetectorConfig& config);
// Every declared setting of `config` as such an object.
nlohmann::json detectorConfigJson(const DetectorConfig& config);

struct FrameRecord {
  int index = 0;            // frame number in the run (0-based)
  std::string source;       // image path, or video path
  int video_frame = -1;     // frame number in the video (-1 for images)
  cv::Size size;            // frame W x H
};

// One frame's detections as a JSON document (schema "gapf.detections/1", detect/README.md).
std::string detectionsToJson(const FrameRecord& frame, const std::vector<Detection>& detections,
                             const ModelInfo& model, const DetectorConfig& config, int indent = 2);

// Index of a `gapf detect` run (schema "gapf.detect-summary/1", detect/README.md).
struct SummaryFrame {
  FrameRecord frame;
  std::string json_file;       // relative to the output directory
  std::string annotated_file;  // "" if not written
  int detections = 0;          // kept detections (obstacle classes)
  int discarded = 0;           // detections of discarded classes (only with keep_discarded)
};
struct SkippedFrame {
  std::string source;
  int video_frame = -1;
  std::string reason;
};
std::string summaryToJson(const std::vector<SummaryFrame>& frames, const std::vector<SkippedFrame>& skipped,
                          const ModelInfo& model, const DetectorConfig& config, const std::string& class_map);

}  // namespace gapf::detect
