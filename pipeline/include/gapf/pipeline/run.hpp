#pragma once
// `gapf run`: frame sequences with telemetry -> detections -> fused 3D obstacles -> G-APF path.
// Per sequence it writes OUT/<sequence>/map.bt, obstacles.json and, last, path.json, all into a
// staging folder renamed into place at the end (batch_safety.hpp); a sequence whose path.json
// has status "exact" is complete (the resume rule, sequenceComplete).
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/mapping/uncertainty.hpp"
#include "gapf/pipeline/keyframes.hpp"
#include "gapf/planning/config.hpp"
#include "gapf/planning/scenario.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gapf::pipeline {

// One sequence found under --input.
struct SequenceInput {
  std::string name;
  std::filesystem::path frames_dir;  // a folder of images (sorted by file name), or
  std::filesystem::path video;       // a video file
  std::filesystem::path telemetry;   // pose file or SRT found beside the frames ("" = none)
  bool telemetry_is_orphan_srt = false;  // an image folder's .srt that no video beside it claims
  std::filesystem::path camera;      // camera.json found beside the frames ("" = none)
};

// --input is a video file (one sequence), a folder of images or with a frames/ folder (one
// sequence, plus one per video beside photos with their own GPS: a DJI card's folder), or a
// folder of such folders and videos (a batch, sorted by name). Beside the frames it looks for
// poses.jsonl, poses.csv, then *.srt / *.SRT (a video's own <stem>.srt; in a card's folder the
// photos' only one no video claims), and camera.json. Throws InputError when nothing usable is found.
std::vector<SequenceInput> discoverSequences(const std::filesystem::path& input);

// A start or goal point: ENU in W, or WGS84 (altitude relative to home).
struct Endpoint {
  std::optional<Vec3> enu;
  std::optional<mapping::Geodetic> wgs84;
};

struct RunConfig {
  std::filesystem::path model;
  std::filesystem::path class_map;  // "" = by name (fits the bundled model)
  detect::DetectorConfig detector{};

  std::filesystem::path telemetry;            // overrides what discovery found
  std::filesystem::path camera;               // overrides what discovery found
  std::optional<double> hfov_deg;             // intrinsics from the frame size when no camera file
  std::optional<mapping::FixedPose> fixed_pose;  // one pose for every frame (folders without telemetry)
  std::optional<mapping::HomePoint> home;
  std::filesystem::path dem;  // --dem: the ground's heights (mapping/README.md "Terrain"); "" = flat at the take-off height
  double video_fps = 0.0;  // 0 = the video's own rate (maps video frames to SRT time)
  std::optional<double> altitude_m;                   // --altitude: SRT height above ground, every frame
  std::optional<mapping::AttitudeDefaults> attitude;  // --pose beside --telemetry: the angles it lacks
  mapping::SrtConfig srt{};            // --config's "srt" and "attitude" (the defaults' angles)
  mapping::ResolveConfig resolve{};    // --config's "resolve": headings from the direction of flight

  Endpoint start, goal;

  std::string planner = "gapf";
  planning::PlannerConfigs planners{};
  planning::StopConfig stop{};
  std::uint64_t seed = 1;
  double safety_radius = planning::kDefaultSafetyRadiusM;
  // Mapped obstacles are estimates (on the sample's exact boxes: tree tops up to 1.6 m low, feet
  // up to 1.3 m off; README "Map margin"): the planner keeps this much more than the safety
  // radius from them. Dropped, with a warning, when the start or goal lies within it.
  // Now 0 by default: each obstacle's own uncertainty (below) replaces it; a value is added on top.
  double map_margin_m = 0.0;
  // Obstacles grown by k sigma_h and raised to their top's upper bound for planning
  // (mapping/README.md "Uncertainty"); the pose-noise model is fusion.uncertainty.pose.
  mapping::InflationConfig inflation{};
  ThreatConfig threat{};

  mapping::LiftConfig lift{};
  mapping::FusionConfig fusion{};
  double map_resolution_m = 0.2;
  double bounds_margin_m = 5.0;
  int frame_step = 1;  // use every k-th frame (> 1: overrides keyframes with step:k)
  KeyframeConfig keyframes{};  // which frames are detected (--keyframes, default auto)
  // Decoded frames a reader thread holds ready while the detector runs on the current one
  // (read_ahead.hpp; pipeline/README-keyframes.md "Read-ahead"); 0 = none, each frame read when
  // its turn comes. Same outputs either way. Off by default: on the 2-core machine measured, the
  // reading (6 ms of CPU per 1280x720 frame) run beside the forward pass slowed it by more than
  // it saved (detect/README.md); 2 is the value to try where decoding costs more.
  int read_ahead = 0;

  bool timings = true;  // false: leave seconds out of path.json (byte-identical reruns)
  std::vector<std::string> exports;  // formats for gapf export, written beside path.json

  CoverageConfig coverage{};      // README "Coverage"
  bool allow_unobserved = false;  // --allow-unobserved: a coverage failure only warns
};

struct SequenceReport {
  std::string name;
  bool resumed = false;  // outputs were complete: skipped
  int frames_total = 0, frames_used = 0, frames_skipped = 0;
  int detections = 0, obstacles = 0;
  std::string status;  // PlanStatus name
  double detect_s = 0, mapping_s = 0, planning_s = 0;
  bool success() const { return resumed || status == "exact"; }
};

// True when OUT/<sequence> holds a complete result: map.bt, obstacles.json and a path.json that
// parses as a gapf.path document with status "exact" (a partial or failed sequence is redone).
bool sequenceComplete(const std::filesystem::path& out_dir);

class Progress;  // run.cpp

// Runs one sequence and writes its outputs atomically. Throws InputError for a sequence that cannot
// run at all (no readable frame, no telemetry for any frame, no camera).
SequenceReport processSequence(const SequenceInput& input, const detect::Detector& detector,
                               const RunConfig& cfg, const std::filesystem::path& out_dir,
                               Progress* progress = nullptr);

struct BatchOptions {
  int shard_index = 0;  // 0-based
  int shard_count = 1;
  bool quiet = false;
  bool force = false;   // rerun complete sequences
};

// The batch: discovery, sharding (sequence i, in name order, belongs to shard i mod n), resume,
// progress. Returns the reports in order. A failing sequence is reported and the batch goes on.
std::vector<SequenceReport> runBatch(const std::filesystem::path& input, const std::filesystem::path& out,
                                     const RunConfig& cfg, const BatchOptions& batch, int& failures);

}  // namespace gapf::pipeline
