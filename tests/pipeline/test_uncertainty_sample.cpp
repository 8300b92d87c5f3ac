// The bundled sample flown with noisy telemetry (horizontal sigma 2 m,
// heading sigma 3 deg, seeded, drawn here) keeps the safety radius from the TRUE world in at least
// 19 of 20 seeds, and as an MP4 + SRT through `gapf run`. Detection runs once (the frames do not
// change with the poses); mapping and planning run per seed through the same library steps as
// `gapf run` (mapping::ObstacleMapper, mapping::inflateForPlanning, world::PrimitiveWorld).
#include "gapf_cli.hpp"
#include "independent_checker.hpp"
#include "pose_noise.hpp"
#include "quoted_figure.hpp"
#include "sample_run.hpp"

#include "gapf/detect/detector.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/mapping/uncertainty.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/planning/scenario.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf;

namespace {

using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)
constexpr double kGpsSigma = 2.0, kHeadingSigma = 3.0;  // the noise
constexpr double kTau = 30.0;                           // GNSS/compass errors drift over tens of seconds
constexpr double kSafety = 0.3;
constexpr int kSeeds = 20;

const auto vec = gapf::testing::vec3Of;

struct Plan {
  planning::PlanResult result;
  gapf::Aabb bounds;
  int reduced = 0;
};

}  // namespace

class NoisySample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const detect::Detector detector(kModel, detect::ClassMap{}, detect::DetectorConfig{});
    camera_ = mapping::loadCameraFile(kSample / "camera.json");
    track_ = mapping::loadPoseFile(kSample / "poses.jsonl");
    track_.resolve(std::nullopt);
    for (const auto& pose : track_.poses()) {
      const cv::Mat bgr = cv::imread((kSample / "frames" / pose.frame).string(), cv::IMREAD_COLOR);
      std::vector<mapping::Detection2D> kept;
      for (const auto& d : detector.detect(bgr))
        if (!d.discarded()) kept.push_back({d.box.x1, d.box.y1, d.box.x2, d.box.y2, *d.obstacle_class, d.score});
      detections_.push_back(std::move(kept));
    }
    for (const auto& [id, o] : gapf::testing::sceneGroundTruth(kSample)) truth_.push_back(o);
    std::ifstream in(kMission);
    const json m = json::parse(in);
    start_ = vec(m["start"]["enu"]);
    goal_ = vec(m["goal"]["enu"]);
  }

  // gapf run's mapping and planning steps over the detections, with poses moved by `noise`.
  static Plan mapAndPlan(gapf::testing::PoseNoiseDraw* noise, const mapping::InflationConfig& inflation) {
    mapping::FusionConfig fusion;
    fusion.uncertainty.pose.gps_sigma_m = kGpsSigma;
    fusion.uncertainty.pose.heading_sigma_deg = kHeadingSigma;
    mapping::ObstacleMapper mapper(camera_, {}, fusion);
    std::vector<Vec3> points;
    for (std::size_t i = 0; i < track_.poses().size(); ++i) {
      mapping::FramePose pose = track_.poses()[i];
      if (noise) {
        *pose.p_W += Vec3(noise->e.next(), noise->n.next(), 0.0);
        pose.heading_deg += noise->h.next();
      }
      const Transform T_W_C = mapping::cameraPoseOf(pose);
      points.push_back(T_W_C.translation());
      mapper.addFrame(static_cast<int>(i), T_W_C, detections_[i]);
    }
    const auto fused = mapper.obstacles();
    const mapping::InflatedMap inflated = mapping::inflateForPlanning(fused, inflation, {start_, goal_}, kSafety);
    points.push_back(start_);
    points.push_back(goal_);
    Plan plan;
    plan.bounds = mapping::mapBounds(inflated.obstacles, points, 5.0, 0.0);
    const world::PrimitiveWorld world(plan.bounds, inflated.obstacles);
    const auto planner = planning::makePlanner("gapf");
    plan.result = planner->solve({&world, &world, start_, goal_, kSafety, 1}, planning::StopConfig{}.make());
    for (const auto& f : inflated.inflation) plan.reduced += f.reduced ? 1 : 0;
    return plan;
  }

  static CameraIntrinsics camera_;
  static mapping::TelemetryTrack track_;
  static std::vector<std::vector<mapping::Detection2D>> detections_;
  static std::vector<gapf::Obstacle> truth_;
  static Vec3 start_, goal_;
};
CameraIntrinsics NoisySample::camera_;
mapping::TelemetryTrack NoisySample::track_;
std::vector<std::vector<mapping::Detection2D>> NoisySample::detections_;
std::vector<gapf::Obstacle> NoisySample::truth_;
Vec3 NoisySample::start_, NoisySample::goal_;

TEST_F(NoisySample, TwentySeedsKeepTheSafetyRadiusFromTheTrueWorld) {
  ASSERT_EQ(detections_.size(), 40u);
  const mapping::InflationConfig inflated{};  // the defaults gapf run uses: k = 2, tops to their upper bound
  mapping::InflationConfig none;
  none.k_sigma = 0.0;
  none.use_top_bound = false;
  int safe = 0, safe_without = 0;
  double length = 0, length_without = 0, least_clearance = 1e9;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    gapf::testing::PoseNoiseDraw a(static_cast<std::uint64_t>(seed), kGpsSigma, kHeadingSigma, kTau, 0.5);
    gapf::testing::PoseNoiseDraw b(static_cast<std::uint64_t>(seed), kGpsSigma, kHeadingSigma, kTau, 0.5);
    const Plan with = mapAndPlan(&a, inflated);
    const Plan without = mapAndPlan(&b, none);  // the same noise, planned on the bare estimates
    ASSERT_EQ(with.result.status, planning::PlanStatus::Exact) << "seed " << seed << ": " << with.result.message;
    const auto check = gapf::testing::checkPath(truth_, with.bounds, with.result.path, kSafety);
    const auto check0 = gapf::testing::checkPath(truth_, without.bounds, without.result.path, kSafety);
    safe += check.ok ? 1 : 0;
    safe_without += check0.ok ? 1 : 0;
    least_clearance = std::min(least_clearance, check.min_clearance);
    length += with.result.length;
    length_without += without.result.length;
    std::printf("[ figures  ] seed %2d: inflated %.2f m, clearance to the truth %.3f m%s | bare %.2f m, %.3f m\n", seed,
                with.result.length, check.min_clearance, with.reduced ? " (inflation reduced at start/goal)" : "",
                without.result.length, check0.min_clearance);
  }
  std::printf("[ figures  ] noise 2 m / 3 deg (Gauss-Markov, tau %.0f s), %d seeds: safe with inflation %d, without %d; "
              "mean length %.2f m vs %.2f m (inflation costs %.2f m, %.1f %%)\n",
              kTau, kSeeds, safe, safe_without, length / kSeeds, length_without / kSeeds, (length - length_without) / kSeeds,
              100.0 * (length - length_without) / length_without);
  EXPECT_GE(safe, 19);
  // The figures mapping/README.md ("Measured") and README.md quote for this test; path figures
  // within 1 % (lengths) and 0.1 m (clearance).
  using gapf::testing::quotedFigure;
  EXPECT_EQ(safe, 20) << "README.md, mapping/README.md: 20 of 20 seeds keep the safety radius";
  EXPECT_EQ(safe_without, 3) << "mapping/README.md: bare estimates, 3 of 20";
  EXPECT_TRUE(quotedFigure(least_clearance, 0.69, 0.1, "mapping/README.md: the least clearance over the seeds [m]"));
  EXPECT_TRUE(quotedFigure(length / kSeeds, 77.49, 0.77, "mapping/README.md: the mean inflated length [m]"));
  EXPECT_TRUE(quotedFigure(length_without / kSeeds, 70.31, 0.70, "mapping/README.md: the mean bare length [m]"));
}

TEST_F(NoisySample, ExactPosesWithTheInflationStillPlan) {
  const Plan p = mapAndPlan(nullptr, mapping::InflationConfig{});
  ASSERT_EQ(p.result.status, planning::PlanStatus::Exact) << p.result.message;
  const auto check = gapf::testing::checkPath(truth_, p.bounds, p.result.path, kSafety);
  std::printf("[ figures  ] exact poses, inflated: %.2f m, clearance to the truth %.3f m\n", p.result.length, check.min_clearance);
  EXPECT_TRUE(check.ok) << check.min_clearance;
  using gapf::testing::quotedFigure;
  EXPECT_TRUE(quotedFigure(p.result.length, 75.68, 0.76, "mapping/README.md: exact poses, library steps, length [m]"));
  EXPECT_TRUE(quotedFigure(check.min_clearance, 2.21, 0.1, "mapping/README.md: exact poses, library steps, clearance [m]"));
}

// The same noise (seed 1) in an SRT beside an MP4 (mp4v) of the sample's frames, through gapf run.
TEST(NoisySampleVideo, Mp4AndNoisySrtKeepTheSafetyRadiusFromTheTrueWorld) {
  const fs::path dir = fs::temp_directory_path() / ("gapf-noisy-video-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  fs::copy_file(kSample / "camera.json", dir / "in/camera.json");
  auto track = mapping::loadPoseFile(kSample / "poses.jsonl");
  track.resolve(std::nullopt);
  {
    cv::VideoWriter writer((dir / "in/DJI_0001.mp4").string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 2.0, cv::Size(960, 540));
    ASSERT_TRUE(writer.isOpened());
    for (const auto& pose : track.poses()) writer.write(cv::imread((kSample / "frames" / pose.frame).string(), cv::IMREAD_COLOR));
  }
  std::ifstream in(kMission);
  const json mission = json::parse(in);
  const GeographicLib::LocalCartesian home(mission["home"]["lat"], mission["home"]["lon"], mission["home"]["alt"]);
  gapf::testing::PoseNoiseDraw noise(1, kGpsSigma, kHeadingSigma, kTau, 0.5);
  std::ofstream srt(dir / "in/DJI_0001.SRT");
  int block = 1;
  for (const auto& pose : track.poses()) {
    // DJI Mini 3 / Mavic 3 dialect, one block per frame (gapf run maps frame i to t = i / fps).
    const Vec3 p = *pose.p_W + Vec3(noise.e.next(), noise.n.next(), 0.0);
    double lat = 0, lon = 0, alt = 0;
    home.Reverse(p.x(), p.y(), p.z(), lat, lon, alt);
    double yaw = std::fmod(pose.heading_deg + noise.h.next() + 540.0, 360.0) - 180.0;
    const int ms0 = (block - 1) * 500, ms1 = block * 500;
    char buf[768];
    std::snprintf(buf, sizeof buf,
                  "%d\n00:00:%02d,%03d --> 00:00:%02d,%03d\n<font size=\"28\">SrtCnt : %d, DiffTime : 500ms\n"
                  "2024-06-01 10:00:%02d,%03d,000\n[iso : 100] [shutter : 1/1000.0] [fnum : 2.8] [ev : 0] "
                  "[latitude: %.6f] [longitude: %.6f] [rel_alt: %.3f abs_alt: %.3f] "
                  "[gb_yaw: %.1f gb_pitch: %.1f gb_roll: 0.0] </font>\n\n",
                  block, ms0 / 1000, ms0 % 1000, ms1 / 1000, ms1 % 1000, block, ms0 / 1000, ms0 % 1000, lat, lon, p.z(), alt, yaw,
                  pose.pitch_deg);
    srt << buf;
    ++block;
  }
  srt.close();
  const auto r = gapf::testing::runGapf("run --input " + (dir / "in/DJI_0001.mp4").string() + " --model " + kModel.string() +
                                  " --mission " + kMission.string() + " --out " + (dir / "out").string() +
                                  " --gps-sigma 2 --heading-sigma 3 --keyframes all --quiet");  // every frame: this test is about the noise
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream pj(dir / "out/DJI_0001/path.json");
  const json path = json::parse(pj);
  EXPECT_EQ(path["sequence"]["frames_used"], 40);
  EXPECT_EQ(path["uncertainty"]["gps_sigma_m"], 2.0);
  EXPECT_EQ(path["uncertainty"]["heading_sigma_deg"], 3.0);
  for (const auto& o : path["obstacles"]) {
    EXPECT_GE(o["uncertainty"]["sigma_h_m"].get<double>(), 2.0) << o["id"];  // at least the GPS sigma
    EXPECT_GE(o["inflation"]["horizontal_m"].get<double>(), 0.0);
  }
  ASSERT_EQ(path["safety_radius_m"].get<double>(), kSafety);
  const auto check = gapf::testing::checkAgainstTruth(gapf::testing::sceneGroundTruth(kSample), path);
  std::printf("[ figures  ] MP4 + noisy SRT: %s, %.2f m, clearance to the truth %.3f m, %d obstacles\n",
              path["status"].get<std::string>().c_str(), path["length_m"].get<double>(), check.min_clearance,
              static_cast<int>(path["obstacles"].size()));
  EXPECT_EQ(path["status"], "exact");
  EXPECT_TRUE(check.ok) << "clearance to the true obstacles " << check.min_clearance;
  using gapf::testing::quotedFigure;
  EXPECT_TRUE(quotedFigure(path["length_m"].get<double>(), 80.84, 0.81, "mapping/README.md: MP4 + noisy SRT, length [m]"));
  EXPECT_TRUE(quotedFigure(check.min_clearance, 3.60, 0.1, "mapping/README.md: MP4 + noisy SRT, clearance [m]"));
  fs::remove_all(dir);
}
