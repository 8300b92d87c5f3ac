// The real-scale sample writer on a small flight: every file, the noise kept apart and as
// configured, the SRT one block per frame, and the same seed giving the same telemetry and truth.
#include "gapf/scene/real_scale.hpp"

#include "gapf/common/atomic_file.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace gapf::scene {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

RealScaleConfig small(const fs::path& out) {
  RealScaleConfig c;
  c.out = out;
  c.frames = 6;
  c.length_m = 60.0;
  c.width = 320;
  c.height = 180;
  c.gps_sigma_m = 2.0;
  c.heading_sigma_deg = 3.0;
  return c;
}

std::vector<json> lines(const fs::path& p) {
  std::vector<json> out;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

TEST(RealScale, WritesAVideoANoisySrtAndTheTruthApart) {
  const fs::path dir = fs::path(GAPF_SCENE_TEST_TMP) / "real-scale-a";
  fs::remove_all(dir);
  writeRealScaleSample(small(dir));
  for (const char* f : {"flight-02.mp4", "flight-02.SRT", "camera.json", "mission.json", "truth/poses.jsonl", "truth/telemetry.srt",
                        "truth/noise.jsonl", "truth/world.json", "truth/obstacles.json", "truth/gt_boxes.jsonl", "truth/sample.json"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "truth/frames"));  // encoded, then removed
  cv::VideoCapture cap((dir / "flight-02.mp4").string());
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 6);
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 320);

  // The SRT's positions are the true ones plus the recorded noise (to the SRT's 1e-6 deg).
  const std::string srt = readFile(dir / "flight-02.SRT");
  const std::regex re(R"(\[latitude: ([-0-9.]+)\] \[longitude: ([-0-9.]+)\].*?\[gb_yaw: ([-0-9.]+))");
  const auto poses = lines(dir / "truth/poses.jsonl");
  const auto noise = lines(dir / "truth/noise.jsonl");
  ASSERT_EQ(poses.size(), 6u);
  ASSERT_EQ(noise.size(), 6u);
  const GeographicLib::LocalCartesian home(47.397742, 8.545594, 488.0);
  std::size_t i = 0;
  double moved = 0.0;
  for (auto it = std::sregex_iterator(srt.begin(), srt.end(), re); it != std::sregex_iterator(); ++it, ++i) {
    ASSERT_LT(i, poses.size());
    double x = 0, y = 0, z = 0;
    home.Forward(std::stod((*it)[1]), std::stod((*it)[2]), poses[i]["alt"].get<double>(), x, y, z);
    const auto enu = poses[i]["enu"].get<std::vector<double>>();
    const auto d = noise[i]["d_enu_m"].get<std::vector<double>>();
    EXPECT_NEAR(x, enu[0] + d[0], 0.1);
    EXPECT_NEAR(y, enu[1] + d[1], 0.15);
    moved += std::hypot(d[0], d[1]);
    double yaw = poses[i]["heading_deg"].get<double>() + noise[i]["d_heading_deg"].get<double>();
    yaw = std::remainder(yaw, 360.0);
    EXPECT_NEAR(std::stod((*it)[3]), yaw, 0.051);
  }
  EXPECT_EQ(i, 6u);
  EXPECT_GT(moved / 6, 0.1);  // there is noise

  const json mission = json::parse(readFile(dir / "mission.json"));
  EXPECT_TRUE(mission.contains("start") && mission.contains("goal") && mission.contains("home"));
}

TEST(RealScale, TheSameSeedGivesTheSameTelemetryAndTruth) {
  const fs::path a = fs::path(GAPF_SCENE_TEST_TMP) / "real-scale-b1", b = fs::path(GAPF_SCENE_TEST_TMP) / "real-scale-b2";
  fs::remove_all(a);
  fs::remove_all(b);
  writeRealScaleSample(small(a));
  writeRealScaleSample(small(b));
  for (const char* f : {"flight-02.SRT", "mission.json", "truth/poses.jsonl", "truth/noise.jsonl", "truth/obstacles.json", "truth/gt_boxes.jsonl"})
    EXPECT_EQ(readFile(a / f), readFile(b / f)) << f;
  EXPECT_EQ(readFile(a / "flight-02.mp4"), readFile(b / "flight-02.mp4"));
  RealScaleConfig other = small(fs::path(GAPF_SCENE_TEST_TMP) / "real-scale-b3");
  other.seed = 22;
  fs::remove_all(other.out);
  writeRealScaleSample(other);
  EXPECT_NE(readFile(a / "truth/noise.jsonl"), readFile(other.out / "truth/noise.jsonl"));
}

TEST(RealScale, BadConfigNamesTheOption) {
  RealScaleConfig c = small(fs::path(GAPF_SCENE_TEST_TMP) / "real-scale-bad");
  auto message = [](const RealScaleConfig& cfg) {
    try {
      writeRealScaleSample(cfg);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  c.frames = 1;
  EXPECT_NE(message(c).find("--frames"), std::string::npos) << message(c);
  c = small(c.out);
  c.gps_sigma_m = -1;
  EXPECT_NE(message(c).find("sigma"), std::string::npos) << message(c);
}

}  // namespace
}  // namespace gapf::scene
