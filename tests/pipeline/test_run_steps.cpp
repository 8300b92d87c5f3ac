// Each named step of one `gapf run` sequence (gapf/pipeline/run_steps.hpp) on its own. The whole
// chain, end to end, is test_run.cpp's.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/pipeline/run_steps.hpp"
#include "gapf/world/primitive_world.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace gapf;
using namespace gapf::pipeline;

namespace {

const fs::path kSource = GAPF_SOURCE_DIR;
const fs::path kSample = kSource / "data/sample/flight-01";

fs::path scratch(const std::string& name) { return gapf::testing::scratchFolder("gapf_run_steps_", name); }

SequenceInput sampleInput() {
  const std::vector<SequenceInput> s = discoverSequences(kSample);
  EXPECT_EQ(s.size(), 1u);
  return s.front();
}

RunConfig fixedPoseConfig() {
  RunConfig cfg;
  cfg.fixed_pose = mapping::FixedPose{30.0, -90.0, 0.0, 0.0};
  cfg.start.enu = Vec3(0, 0, 5);
  cfg.goal.enu = Vec3(20, 0, 5);
  return cfg;
}

// A frame stage without frames (no obstacles) seen from cameras at `cameras`.
FrameStage emptyFrames(const RunConfig& cfg, const std::vector<Vec3>& cameras) {
  FrameStage f(cfg.lift.ground_z, cfg.lift.max_range_m, cfg.coverage);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(640, 480, 80.0);
  f.camera = k;
  f.mapper.emplace(k, cfg.lift, cfg.fusion);
  f.camera_positions = cameras;
  f.keyframes = nlohmann::json::object();
  return f;
}

TEST(RunSteps, RemoveStaleTemporariesKeepsOutputs) {
  const fs::path d = scratch("stale");
  std::ofstream(d / ".path.json.tmp.123") << "x";
  std::ofstream(d / "path.json") << "{}";
  removeStaleTemporaries(d);
  EXPECT_FALSE(fs::exists(d / ".path.json.tmp.123"));
  EXPECT_TRUE(fs::exists(d / "path.json"));
  removeStaleTemporaries(d / "absent");  // nothing to do, no error
}

TEST(RunSteps, LoadSequencePoses) {
  const SequenceInput in = sampleInput();
  // The pose file beside the frames, resolved into W with its own origin.
  const SequencePoses found = loadSequencePoses(in, RunConfig{});
  EXPECT_EQ(found.source.filename(), "poses.jsonl");
  ASSERT_FALSE(found.track.empty());
  for (const auto& p : found.track.poses()) EXPECT_TRUE(p.p_W.has_value());
  // The fixed pose: no source, W's origin only from --home.
  RunConfig cfg = fixedPoseConfig();
  SequencePoses fixed = loadSequencePoses(in, cfg);
  EXPECT_TRUE(fixed.source.empty());
  EXPECT_TRUE(fixed.track.isFixed());
  EXPECT_FALSE(fixed.geo.has_value());
  cfg.home = mapping::HomePoint{47.0, 8.0, 400.0};
  fixed = loadSequencePoses(in, cfg);
  ASSERT_TRUE(fixed.geo.has_value());
  EXPECT_DOUBLE_EQ(fixed.geo->originLat(), 47.0);
  // No telemetry at all: a user error naming the sequence.
  SequenceInput bare = in;
  bare.telemetry.clear();
  try {
    loadSequencePoses(bare, RunConfig{});
    ADD_FAILURE() << "no telemetry accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no telemetry found"), std::string::npos) << e.what();
  }
}

TEST(RunSteps, DetectAndLiftUsesTheKeyframes) {
  const SequenceInput in = sampleInput();
  RunConfig cfg;
  cfg.frame_step = 10;
  const detect::Detector detector(kSource / "models/gapf-yolov8n.onnx");
  const SequencePoses poses = loadSequencePoses(in, cfg);
  SequenceReport report;
  const FrameStage f = detectAndLift(in, detector, cfg, poses, report, nullptr);
  EXPECT_GT(report.frames_total, 10);
  EXPECT_EQ(report.frames_used, (report.frames_total + 9) / 10);  // every 10th frame, from 0
  EXPECT_EQ(f.track_rows.size(), static_cast<size_t>(report.frames_used));
  EXPECT_EQ(f.camera_positions.size(), static_cast<size_t>(report.frames_used));
  ASSERT_TRUE(f.camera.has_value());
  EXPECT_GT(report.detections, 0);
  EXPECT_FALSE(f.mapper->obstacles().empty());
  EXPECT_EQ(f.keyframes.value("rule", ""), "step:10");
  // Frames that are not images: no usable frame, a user error.
  const fs::path junk = scratch("junk");
  std::ofstream(junk / "a.jpg") << "not a jpeg";
  SequenceInput bad = in;
  bad.frames_dir = junk;
  bad.video.clear();
  SequenceReport r2;
  EXPECT_THROW(detectAndLift(bad, detector, fixedPoseConfig(), loadSequencePoses(bad, fixedPoseConfig()), r2, nullptr), InputError);
  EXPECT_EQ(r2.frames_skipped, 1);
}

TEST(RunSteps, BuildSequenceMapBoundsThePlanningVolume) {
  const RunConfig cfg = fixedPoseConfig();
  const SequencePoses poses = loadSequencePoses(sampleInput(), cfg);
  // A camera 30 m up and 40 m east: it widens the box horizontally, not upwards.
  const SequenceMap m = buildSequenceMap(sampleInput(), cfg, poses, emptyFrames(cfg, {Vec3(40, 0, 30)}));
  EXPECT_TRUE(m.fused.empty());
  EXPECT_EQ(m.start, Vec3(0, 0, 5));
  EXPECT_EQ(m.goal, Vec3(20, 0, 5));
  EXPECT_DOUBLE_EQ(m.bounds.min.z(), cfg.lift.ground_z);
  EXPECT_DOUBLE_EQ(m.bounds.max.z(), 5.0 + cfg.bounds_margin_m);
  EXPECT_DOUBLE_EQ(m.bounds.max.x(), 40.0 + cfg.bounds_margin_m);
  EXPECT_TRUE(m.obstacle_list.is_array());
  // A WGS84 goal needs a geodetic W.
  RunConfig geo = cfg;
  geo.goal = Endpoint{std::nullopt, mapping::Geodetic{47.0, 8.0, 5.0}};
  EXPECT_THROW(buildSequenceMap(sampleInput(), geo, poses, emptyFrames(geo, {})), InputError);
}

TEST(RunSteps, PlanningMarginIsDroppedNearTheEndpoints) {
  gapf::Obstacle o;
  o.id = "T1";
  o.shape = gapf::Shape::Sphere;
  o.p_W = Vec3(0, 1.5, 5);
  o.radius = 1.0;
  const world::PrimitiveWorld world({Vec3(-10, -10, 0), Vec3(30, 10, 10)}, {o});
  // The start is 0.5 m from the sphere: a 0.3 m radius fits, 0.3 + 1 m does not.
  EXPECT_DOUBLE_EQ(planningMargin(world, Vec3(0, 0, 5), Vec3(20, 0, 5), 0.3, 1.0, "s"), 0.0);
  EXPECT_DOUBLE_EQ(planningMargin(world, Vec3(10, -5, 5), Vec3(20, 0, 5), 0.3, 1.0, "s"), 1.0);
  EXPECT_DOUBLE_EQ(planningMargin(world, Vec3(0, 0, 5), Vec3(20, 0, 5), 0.3, 0.0, "s"), 0.0);
}

TEST(RunSteps, PlanDocumentAndOutputs) {
  RunConfig cfg = fixedPoseConfig();
  cfg.timings = false;
  cfg.exports = {"csv"};
  cfg.home = mapping::HomePoint{47.0, 8.0, 400.0};  // the exports are in WGS84
  const SequenceInput in = sampleInput();
  const SequencePoses poses = loadSequencePoses(in, cfg);
  FrameStage frames = emptyFrames(cfg, {Vec3(0, 0, 30), Vec3(20, 0, 30)});
  for (const Vec3& c : frames.camera_positions) {
    mapping::FramePose p = poses.track.poses().front();
    p.p_W = c;
    frames.track_rows.push_back({static_cast<int>(frames.track_rows.size()), "f", p});
    frames.coverage.addFrame(*frames.camera, mapping::cameraPoseOf(p));
  }
  SequenceMap map = buildSequenceMap(in, cfg, poses, frames);
  gapf::Obstacle far;  // one obstacle off the route, so that the path has a finite clearance
  far.id = "T1";
  far.p_W = Vec3(10, 8, 2);
  far.radius = 1.0;
  map.inflated.obstacles.push_back(far);
  const SequencePlan plan = planSequence(cfg, map, in.name);
  EXPECT_EQ(plan.planner, "gapf");
  EXPECT_EQ(plan.result.status, planning::PlanStatus::Exact);
  SequenceReport report;
  report.frames_used = 2;
  report.status = "stale";  // sequenceDocument sets it
  detect::ModelInfo model;
  model.path = "m.onnx";
  const nlohmann::json doc = sequenceDocument(in, model, cfg, poses, frames, map, plan, report);
  EXPECT_EQ(doc["format"], "gapf.path");
  EXPECT_EQ(doc["generator"].get<std::string>().rfind("gapf ", 0), 0u);
  EXPECT_EQ(doc["sequence"]["name"], in.name);
  EXPECT_EQ(doc["sequence"]["frames_used"], 2);
  EXPECT_EQ(doc["model"]["file"], "m.onnx");
  EXPECT_EQ(doc["telemetry"]["source"], "fixed pose");
  // Both cameras see the whole route: the planner's status stands, in the document and the report.
  EXPECT_EQ(doc["status"], "exact");
  EXPECT_EQ(report.status, "exact");
  EXPECT_EQ(doc["coverage"]["verdict"], "observed");
  EXPECT_DOUBLE_EQ(doc["safety_radius_m"].get<double>(), cfg.safety_radius);
  EXPECT_EQ(doc["obstacles"], map.obstacle_list);
  EXPECT_FALSE(doc.contains("timing"));
  EXPECT_FALSE(doc["statistics"].contains("total_seconds"));
  EXPECT_DOUBLE_EQ(doc["home"]["alt"].get<double>(), 400.0);
  const fs::path out = scratch("outputs");
  writeMapFiles(in, cfg, map, out);
  writeSequenceOutputs(doc, cfg, frames, poses, out);
  for (const char* f : {"map.bt", "obstacles.json", "path.json", "path.csv", "track.csv", "track.geojson"}) EXPECT_TRUE(fs::exists(out / f)) << f;

  // The same plan seen only from a camera 60 m off the route: the coverage verdict replaces the
  // planner's exact, in the document and in the report the batch summary prints.
  FrameStage far_frames = emptyFrames(cfg, {Vec3(60, 0, 30)});
  {
    mapping::FramePose p = poses.track.poses().front();
    p.p_W = Vec3(60, 0, 30);
    far_frames.track_rows.push_back({0, "f", p});
    far_frames.coverage.addFrame(*far_frames.camera, mapping::cameraPoseOf(p));
  }
  SequenceReport far_report;
  far_report.frames_used = 1;
  const nlohmann::json far_doc = sequenceDocument(in, model, cfg, poses, far_frames, map, plan, far_report);
  EXPECT_EQ(far_doc["status"], "unobserved");
  EXPECT_EQ(far_report.status, "unobserved");
  EXPECT_EQ(far_doc["planner_status"], "exact");
  EXPECT_FALSE(far_report.success());
}

}  // namespace
