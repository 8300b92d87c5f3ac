#pragma once
// The named steps of one `gapf run` sequence (processSequence, run.cpp, calls them in this
// order). Each is a function of what the steps before it produced, so that each can be tested
// alone (tests/pipeline/test_run_steps.cpp):
//   removeStaleTemporaries -> loadSequencePoses -> checkSequenceInputs -> detectAndLift -> buildSequenceMap ->
//   writeMapFiles -> planSequence (with the margin policy, planningMargin) -> sequenceDocument ->
//   writeSequenceOutputs.
#include "gapf/common/camera.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/mapping/terrain.hpp"
#include "gapf/mapping/uncertainty.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/pipeline/run.hpp"
#include "gapf/pipeline/track.hpp"
#include "gapf/planning/planner.hpp"
#include "gapf/world/primitive_world.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gapf::pipeline {

// Temporary files of an earlier run that was killed before its renames (".<name>.tmp.<pid>"):
// never outputs, removed.
void removeStaleTemporaries(const std::filesystem::path& out_dir);

// The sequence's telemetry, resolved into W: the fixed pose (--pose), else --telemetry, else the
// file found beside the frames. W's origin: --home (or the mission's), else the telemetry's own.
// The ground: --dem's heights over the flight (InputError naming the DEM when it does not cover
// a camera, the start or the goal), else flat at the take-off height (lift.ground_z).
struct SequencePoses {
  mapping::TelemetryTrack track;
  std::filesystem::path source;  // "" for the fixed pose
  std::optional<mapping::GeoFrame> geo;
  std::shared_ptr<const mapping::Terrain> terrain;
};
SequencePoses loadSequencePoses(const SequenceInput& in, const RunConfig& cfg);

// Before any frame is decoded: throws InputError (exit 2) naming the telemetry file, the frame
// and the limit for a camera below the ground or not finite, a start or goal below the ground,
// and a flight whose planning volume would exceed the map's addressable range (OctoMap's
// 32768 voxels of octomap.resolution_m on each side of the home point).
void checkSequenceInputs(const SequenceInput& in, const RunConfig& cfg, const SequencePoses& poses);

// Every frame: matched to its pose, chosen or not as a keyframe, detected, lifted into the
// obstacle mapper; skipped frames listed with the reason. Fills report's frame counts and the
// detect/mapping seconds. Throws InputError when no frame is usable.
struct FrameStage {
  FrameStage(double ground_z, double max_range_m, const CoverageConfig& coverage_config)
      : coverage(ground_z, max_range_m, coverage_config) {}
  std::optional<mapping::ObstacleMapper> mapper;
  std::optional<CameraIntrinsics> camera;  // the first frame's
  // Every distinct camera used, with where it came from ("--camera", "camera.json", "--hfov", or
  // the photo metadata's source): photos of several cameras each keep their own.
  std::vector<std::pair<CameraIntrinsics, std::string>> cameras;
  std::vector<Vec3> camera_positions;  // of the used frames
  std::vector<TrackRow> track_rows;    // track.csv / track.geojson
  GroundCoverage coverage;             // README "Coverage"
  nlohmann::json skipped = nlohmann::json::array();  // [{"frame", "reason"}]
  nlohmann::json keyframes;                          // KeyframeSelector::toJson
};
FrameStage detectAndLift(const SequenceInput& in, const detect::Detector& detector, const RunConfig& cfg,
                         const SequencePoses& poses, SequenceReport& report, Progress* progress);

// The fused obstacles, start and goal in W, the obstacles inflated for planning and the planning
// volume (README.md: cameras widen it horizontally only; the floor is the ground).
struct SequenceMap {
  std::vector<mapping::FusedObstacle> fused;
  std::vector<gapf::Obstacle> obstacles;  // the estimates, as written to map.bt
  mapping::InflatedMap inflated;              // what the planner avoids
  std::vector<gapf::Obstacle> ground;         // and a DEM's ground (terrain_obstacles.hpp); none when flat
  Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
  gapf::Aabb bounds;
  nlohmann::json obstacle_list;  // obstacles.json's and path.json's "obstacles"
};
SequenceMap buildSequenceMap(const SequenceInput& in, const RunConfig& cfg, const SequencePoses& poses,
                             const FrameStage& frames);

// map.bt and obstacles.json into out_dir.
void writeMapFiles(const SequenceInput& in, const RunConfig& cfg, const SequenceMap& map, const std::filesystem::path& out_dir);

// The margin policy: cfg.map_margin_m on top of the safety radius, dropped to 0 (with a warning)
// when the start or goal lies within it of a mapped obstacle.
double planningMargin(const world::PrimitiveWorld& world, const Vec3& start, const Vec3& goal, double safety_radius,
                      double map_margin_m, const std::string& sequence);

struct SequencePlan {
  std::string planner;  // its name
  double margin_m = 0.0;
  planning::PlanResult result;
};
// Plans from start to goal around the inflated obstacles (seconds into report.planning_s).
SequencePlan planSequence(const RunConfig& cfg, const SequenceMap& map, const std::string& sequence);

// path.json: the shared path document plus the run's own fields; applies the coverage rule, which
// sets report.status.
nlohmann::json sequenceDocument(const SequenceInput& in, const detect::ModelInfo& model, const RunConfig& cfg,
                                const SequencePoses& poses, const FrameStage& frames, const SequenceMap& map,
                                const SequencePlan& plan, SequenceReport& report);

// The exports (cfg.exports), track files, then path.json last: its presence marks the sequence
// complete.
void writeSequenceOutputs(const nlohmann::json& doc, const RunConfig& cfg, const FrameStage& frames, const SequencePoses& poses,
                          const std::filesystem::path& out_dir);

}  // namespace gapf::pipeline
