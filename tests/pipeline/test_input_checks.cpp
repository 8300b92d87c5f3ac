// Every input check that can be made before detection is made before it, and each exit 2 names
// the file, the field and the limit: telemetry extents against the map's addressable range,
// poses and endpoints below the ground, resolutions, cameras (focal length, distortion that folds
// over the image), mission keys, start/goal conflicts, seeds. None of these runs the detector
// (the run leaves no sequence folder or staging folder behind).
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf::testing;

namespace {

class InputChecks : public SampleRunTest {
 protected:
  InputChecks() : SampleRunTest("gapf-input-checks-") {}
  void SetUp() override {
    SampleRunTest::SetUp();
    seq_ = cutSample(dir_ / "in/seq", 0, 3);
  }
  std::string run(const std::string& extra, bool mission = true) const {
    return "run --input " + seq_.string() + " --model " + kModel.string() + (mission ? " --mission " + kMission.string() : "") +
           " --out " + (dir_ / "out").string() + " --quiet " + extra;
  }
  // Rewrites every pose of the cut sequence through `edit`.
  void editPoses(const std::function<void(json&, int)>& edit) {
    std::ifstream in(seq_ / "poses.jsonl");
    std::string all, line;
    for (int i = 0; std::getline(in, line); ++i) {
      json p = json::parse(line);
      edit(p, i);
      all += p.dump() + "\n";
    }
    std::ofstream(seq_ / "poses.jsonl", std::ios::trunc) << all;
  }
  void expectRefused(const std::string& args, const std::vector<std::string>& needles) {
    const CliResult r = runGapf(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    for (const auto& n : needles) EXPECT_NE(r.output.find(n), std::string::npos) << "'" << n << "' in\n" << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out/seq")) << args;
  }
  fs::path seq_;
};

TEST_F(InputChecks, AFlightBeyondTheMapsRangeIsRefusedNamingTheExtentAndTheLimit) {
  editPoses([](json& p, int) {  // an SRT from another continent: 1000 km from the home point
    p["enu"][0] = p["enu"][0].get<double>() + 1e6;
    p.erase("lat");
    p.erase("lon");
  });
  expectRefused(run(""), {"poses.jsonl", "beyond the map's range of +-6553", "E [", "octomap.resolution_m"});
}

TEST_F(InputChecks, ACameraBelowTheGroundIsRefused) {
  editPoses([](json& p, int i) {
    if (i == 1) p["enu"][2] = -50.0;
  });
  expectRefused(run(""), {"poses.jsonl", "frame_0001.jpg", "50.0 m below the ground"});
}

TEST_F(InputChecks, APoseAt1e308IsRefusedByTheReader) {
  editPoses([](json& p, int i) {
    if (i == 0) p["enu"][2] = 1e308;
  });
  expectRefused(run(""), {"poses.jsonl:1", "out of range"});
  const CliResult t = runGapf("telemetry --input " + (seq_ / "poses.jsonl").string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(t.exit_code, 2) << t.output;
  EXPECT_FALSE(fs::exists(dir_ / "t.csv"));
}

// In an SRT, such a block is damaged: skipped and counted like the others, never printed.
TEST_F(InputChecks, AnSrtAltitudeAt1e308IsADamagedBlock) {
  std::ofstream(dir_ / "f.srt") << "1\n00:00:00,000 --> 00:00:00,033\n[latitude: 47.0] [longitude: 8.0] [rel_alt: 1e308 abs_alt: 500]\n\n"
                                   "2\n00:00:00,033 --> 00:00:00,066\n[latitude: 47.0001] [longitude: 8.0] [rel_alt: 30 abs_alt: 500]\n\n"
                                   "3\n00:00:00,066 --> 00:00:00,100\n[latitude: 47.0002] [longitude: 8.0] [rel_alt: 30 abs_alt: 500]\n\n";
  const CliResult t = runGapf("telemetry --input " + (dir_ / "f.srt").string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("1 of 3 blocks skipped"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("block 1: rel_alt 1e+308 m out of range [-1e6, 1e6]"), std::string::npos) << t.output;
  EXPECT_EQ(slurp(dir_ / "t.csv").find("1000000000000"), std::string::npos) << slurp(dir_ / "t.csv");
}

TEST_F(InputChecks, AGoalBelowTheGroundIsRefused) {
  expectRefused(run("--start -28,-26,5 --goal 22,22,-3", false), {"goal", "below the ground"});
}

TEST_F(InputChecks, ResolutionsOutsideTheirBoundsAreRefused) {
  for (const std::string r : {"0.001", "1e6"}) {
    std::ofstream(dir_ / "m.json") << R"({"octomap": {"resolution_m": )" + r + "}}";
    expectRefused(run("--config " + (dir_ / "m.json").string()), {"m.json", "octomap.resolution_m", "[0.01, 10]"});
  }
}

TEST_F(InputChecks, ImplausibleCamerasAreRefused) {
  std::ofstream(seq_ / "camera.json", std::ios::trunc)
      << R"({"width": 960, "height": 540, "fx": 660, "fy": 660, "cx": 480, "cy": 270, "distortion": [50, -300, 0.5, 0.5, 1000]})";
  expectRefused(run(""), {"camera.json", "\"distortion\" moves pixel", "not a lens correction"});
  std::ofstream(seq_ / "camera.json", std::ios::trunc)  // r_d = r (1 - 0.7 r^2) turns back at r = 0.69, inside the frame (0.83)
      << R"({"width": 960, "height": 540, "fx": 660, "fy": 660, "cx": 480, "cy": 270, "distortion": [-0.7, 0, 0, 0, 0]})";
  expectRefused(run(""), {"camera.json", "not monotonic"});
  std::ofstream(seq_ / "camera.json", std::ios::trunc) << R"({"width": 960, "height": 540, "fx": 1e12, "fy": 1e12})";
  expectRefused(run(""), {"camera.json", "\"fx\" = 1e+12 px", "[0.5, 179] deg"});
}

TEST_F(InputChecks, MissionKeysAndEndpointConflicts) {
  std::ofstream(dir_ / "typo.json") << R"({"start": {"geo": {"lat": 47.4, "lon": 8.5, "alt": 5}}, "goal": {"enu": [1, 1, 5]}})";
  expectRefused("run --input " + seq_.string() + " --model " + kModel.string() + " --mission " + (dir_ / "typo.json").string() +
                    " --out " + (dir_ / "out").string(),
                {"typo.json", "start.\"geo\": unknown key", "enu, wgs84"});
  std::ofstream(dir_ / "top.json") << R"({"start": {"enu": [0, 0, 5]}, "goal": {"enu": [1, 1, 5]}, "hom": {"lat": 1, "lon": 2}})";
  expectRefused("run --input " + seq_.string() + " --model " + kModel.string() + " --mission " + (dir_ / "top.json").string() +
                    " --out " + (dir_ / "out").string(),
                {"\"hom\": unknown key"});
  expectRefused(run("--start 0,0,5"), {"--start and --mission"});
  expectRefused(run("--goal-geo 47.4,8.5,5"), {"--goal-geo and --mission"});
}

TEST_F(InputChecks, SeedsOutOfRangeAreRefused) {
  for (const std::string seed : {"-1", "18446744073709551616", "1e3"}) expectRefused(run("--seed " + seed), {"--seed", seed});
  const CliResult plan = runGapf("plan --scenario " + (fs::path(GAPF_SOURCE_DIR) / "data/scenarios/paper-simple.json").string() +
                                 " --seed -1 --out " + (dir_ / "p.json").string());
  EXPECT_EQ(plan.exit_code, 2) << plan.output;
}

}  // namespace
