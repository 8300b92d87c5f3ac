// Regressions through the real executable: coverage (no silent success on thin data),
// the resume rule, number checks, truncated frames and output failures (exit codes, OS reasons,
// no leftovers). The SIGTERM-then-resume test sits beside the kill -9 one in test_run.cpp.
#include "gapf_cli.hpp"
#include "quoted_figure.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)

namespace {

const fs::path kScenario = fs::path(GAPF_SOURCE_DIR) / "data/scenarios/paper-simple.json";

// Files under `dir` whose name marks a temporary (atomic writes, staging folders).
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  return out;
}

class Hardening : public gapf::testing::SampleRunTest {
 protected:
  Hardening() : SampleRunTest("gapf-hard-") {}

  // Frames [first, first + n_frames) of the sample with the poses of only the first n_poses of
  // them.
  fs::path cut(const std::string& name, int first, int n_frames, int n_poses) {
    return gapf::testing::cutSample(dir_ / "in" / name, first, n_frames, n_poses);
  }
  std::string args(const fs::path& input, const fs::path& out) const {
    return "run --input " + input.string() + " --model " + kModel.string() + " --mission " + kMission.string() + " --out " +
           out.string() + " --no-timings --quiet";
  }
};

}  // namespace

// A pose file that stops after 3 of 40 frames.
TEST_F(Hardening, ThreePosesOfFortyFramesExitsOneWithACoverageStatus) {
  const fs::path seq = cut("thin", 0, 40, 3);
  const CliResult r = runGapf(args(seq, dir_ / "out"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const json path = readJson(dir_ / "out/thin/path.json");
  EXPECT_EQ(path["status"], "too_few_frames") << path["message"];
  EXPECT_EQ(path["sequence"]["frames_skipped"], 37);
  EXPECT_NE(path["message"].get<std::string>().find("37 of 40 frames skipped"), std::string::npos) << path["message"];
  // The path over ground the three frames did not see is measured and reported.
  const json& c = path["coverage"];
  EXPECT_GT(c["path_unobserved_fraction"].get<double>(), 0.3) << c.dump();
  EXPECT_NEAR(c["path_length_m"].get<double>(), path["length_m"].get<double>(), 1e-6);
  EXPECT_EQ(c["footprints"].size(), 3u);
  std::printf("[ figures  ] 3 of 40 poses: %.1f of %.1f m (%.0f%%) of the path over unobserved ground\n",
              c["path_unobserved_m"].get<double>(), c["path_length_m"].get<double>(),
              100 * c["path_unobserved_fraction"].get<double>());
  EXPECT_TRUE(gapf::testing::quotedFigure(100 * c["path_unobserved_fraction"].get<double>(), 71, 1.0,
                                          "README.md (Coverage): the thin run's unobserved share [%]"));
  // The top view shades the observed ground: some of the plot, not all of it.
  const CliResult plot = runGapf("plot --path " + (dir_ / "out/thin/path.json").string() + " --out " + (dir_ / "plot").string());
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  const cv::Mat top = cv::imread((dir_ / "plot/thin-top.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(top.empty());
  cv::Mat shaded;
  cv::inRange(top, cv::Scalar(200, 236, 204), cv::Scalar(200, 236, 204), shaded);
  const double share = static_cast<double>(cv::countNonZero(shaded)) / static_cast<double>(top.total());
  EXPECT_GT(share, 0.02);
  EXPECT_LT(share, 0.6);
}

// A sequence that did not fully succeed is redone, not "complete (skipped)".
TEST_F(Hardening, AFailedSequenceIsRedoneOnRerun) {
  const fs::path seq = cut("short", 0, 4, 4);  // 4 frames see a fraction of the mission's path
  const CliResult first = runGapf(args(seq, dir_ / "out"));
  ASSERT_EQ(first.exit_code, 1) << first.output;
  EXPECT_EQ(readJson(dir_ / "out/short/path.json")["status"], "unobserved");
  EXPECT_EQ(readJson(dir_ / "out/short/path.json")["planner_status"], "exact");
  // The rerun does it again (same verdict, not skipped) ...
  const CliResult again = runGapf("run --input " + seq.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
                                  " --out " + (dir_ / "out").string() + " --no-timings");
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_EQ(again.output.find("complete (skipped)"), std::string::npos) << again.output;
  // ... and with the user's opt-in it succeeds; only then is it complete.
  const CliResult allowed = runGapf(args(seq, dir_ / "out") + " --allow-unobserved");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
  const json path = readJson(dir_ / "out/short/path.json");
  EXPECT_EQ(path["status"], "exact");
  EXPECT_TRUE(path["coverage"]["allow_unobserved"].get<bool>());
  EXPECT_NE(path["message"].get<std::string>().find("--allow-unobserved"), std::string::npos);
  const CliResult skipped = runGapf("run --input " + seq.string() + " --model " + kModel.string() + " --mission " +
                                    kMission.string() + " --out " + (dir_ / "out").string() + " --no-timings --allow-unobserved");
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_NE(skipped.output.find("complete (skipped)"), std::string::npos) << skipped.output;
  EXPECT_TRUE(leftovers(dir_ / "out").empty());
}

TEST_F(Hardening, ATimedOutPartialPathIsRedoneOnRerun) {
  const fs::path seq = cut("slow", 0, 4, 4);
  // A planning budget too small to reach the goal: the partial path is written, exit 1.
  const CliResult first = runGapf(args(seq, dir_ / "out") + " --allow-unobserved --time-limit 0.000001");
  ASSERT_EQ(first.exit_code, 1) << first.output;
  EXPECT_TRUE(readJson(dir_ / "out/slow/path.json")["partial"].get<bool>());
  const CliResult fixed = runGapf("run --input " + seq.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
                                  " --out " + (dir_ / "out").string() + " --no-timings --allow-unobserved");
  EXPECT_EQ(fixed.exit_code, 0) << fixed.output;
  EXPECT_EQ(fixed.output.find("complete (skipped)"), std::string::npos) << fixed.output;
  EXPECT_EQ(readJson(dir_ / "out/slow/path.json")["status"], "exact");
}

TEST_F(Hardening, ATruncatedJpegIsSkippedAndCounted) {
  const fs::path seq = cut("cut", 0, 4, 4);
  const fs::path frame = seq / "frames/frame_0002.jpg";
  const std::string bytes = slurp(frame);
  std::ofstream(frame, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  const CliResult r = runGapf(args(seq, dir_ / "out") + " --allow-unobserved");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const json path = readJson(dir_ / "out/cut/path.json");
  EXPECT_EQ(path["sequence"]["frames_used"], 3);
  ASSERT_EQ(path["sequence"]["skipped"].size(), 1u);
  EXPECT_EQ(path["sequence"]["skipped"][0]["frame"], "frame_0002.jpg");
  EXPECT_NE(path["sequence"]["skipped"][0]["reason"].get<std::string>().find("truncated JPEG"), std::string::npos);
  // gapf detect reports it the same way.
  const CliResult d = runGapf("detect --model " + kModel.string() + " --input " + frame.string());
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find("truncated JPEG"), std::string::npos) << d.output;
}

// Numbers: every numeric option rejects NaN, inf and out-of-range values, naming it.
TEST_F(Hardening, BadNumbersAreUsageErrorsNamingTheOption) {
  const std::string run = args(kSample, dir_ / "out");
  struct Case {
    std::string args, needle;
  };
  fs::create_directories(dir_ / "a-folder");
  std::ofstream(dir_ / "mission-91.json") << R"({"start": {"enu": [0, 0, 5]}, "goal": {"enu": [1, 1, 5]}, "home": {"lat": 91, "lon": 8}})";
  std::ofstream(dir_ / "mission-far.json") << R"({"start": {"enu": [0, 0, 1e308]}, "goal": {"enu": [1, 1, 5]}})";
  const std::vector<Case> cases = {
      {run + " --hfov 0", "--hfov"},
      {run + " --hfov nan", "--hfov"},
      {run + " --hfov 180", "--hfov"},
      {run + " --safety-radius inf", "--safety-radius"},
      {run + " --safety-radius nan", "--safety-radius"},
      {run + " --safety-radius -1", "--safety-radius"},
      {run + " --map-margin nan", "--map-margin"},
      {run + " --map-margin -1", "--map-margin"},
      {run + " --conf 1.5", "--conf"},
      {run + " --conf nan", "--conf"},
      {run + " --frame-step 0", "--frame-step"},
      {run + " --frame-step -3", "--frame-step"},
      {run + " --telemetry " + (dir_ / "a-folder").string(), "directory"},
      {run + " --home 91,8", "latitude"},
      {run + " --start 0,0,1e308", "--start"},
      {run + " --pose 30,-200,0", "--pose"},
      {"run --input " + kSample.string() + " --model " + kModel.string() + " --mission " + (dir_ / "mission-91.json").string(), "latitude"},
      {"run --input " + kSample.string() + " --model " + kModel.string() + " --mission " + (dir_ / "mission-far.json").string(), "enu"},
      {"detect --model " + kModel.string() + " --input " + kSample.string() + " --conf nan", "--conf"},
      {"detect --model " + kModel.string() + " --input " + kSample.string() + " --iou inf", "--iou"},
      {"plot --detect-summary x.json --video " + (dir_ / "v.avi").string() + " --fps nan", "--fps"},
  };
  for (const Case& c : cases) {
    const CliResult r = runGapf(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.needle), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Hardening, ExportRejectsNonFiniteAndHugeValues) {
  // A path document with a waypoint at 1e308: refused with the field named, never "Altitude": null.
  json doc = readJson(fs::path(GAPF_SOURCE_DIR) / "tests/pipeline/data/paper-complex-final.json");
  doc["waypoints"][1]["enu"][2] = 1e308;
  std::ofstream(dir_ / "far.json") << doc.dump();
  const CliResult r = runGapf("export --path " + (dir_ / "far.json").string() + " --format plan --home 47.4,8.5,500 --out " +
                              (dir_ / "far.plan").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("waypoints[1].enu"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "far.plan"));
  const std::string good = "export --path " + (fs::path(GAPF_SOURCE_DIR) / "tests/pipeline/data/paper-complex-final.json").string() +
                           " --format plan --home 47.4,8.5,500 --out " + (dir_ / "x.plan").string();
  for (const std::string bad : {" --tolerance nan", " --tolerance inf", " --cruise-speed inf", " --hover-speed 0", " --home 47,8,1e308"}) {
    const CliResult b = runGapf(good + bad);
    EXPECT_EQ(b.exit_code, 2) << bad << "\n" << b.output;
    EXPECT_NE(b.output.find(bad.substr(1, bad.find(' ', 1) - 1)), std::string::npos) << b.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.plan"));
}

// Outputs: a path under a regular file or an existing directory is a usage error (2)
// whose message names the file and the OS reason; nothing is left behind.
TEST_F(Hardening, OutputPathProblemsExitTwoWithTheOsReason) {
  std::ofstream(dir_ / "a-file") << "x";
  fs::create_directories(dir_ / "a-dir");
  const std::string final_doc = (fs::path(GAPF_SOURCE_DIR) / "tests/pipeline/data/paper-complex-final.json").string();
  struct Case {
    std::string args, reason;
  };
  const std::vector<Case> cases = {
      {"plan --scenario " + kScenario.string() + " --out " + (dir_ / "a-file/path.json").string(), "Not a directory"},
      {"plan --scenario " + kScenario.string() + " --out " + (dir_ / "a-dir").string(), "Is a directory"},
      {"export --path " + final_doc + " --format geojson --home 47.4,8.5,500 --out " + (dir_ / "a-file/x.geojson").string(), "Not a directory"},
      {"export --path " + final_doc + " --format geojson --home 47.4,8.5,500 --out " + (dir_ / "a-dir").string(), "Is a directory"},
      {"plot --path " + final_doc + " --out " + (dir_ / "a-file").string(), "Not a directory"},
  };
  for (const Case& c : cases) {
    const CliResult r = runGapf(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.reason), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Success"), std::string::npos) << r.output;
  }
  EXPECT_TRUE(leftovers(dir_).empty());
  // gapf run: the sequence folder under a regular file.
  const CliResult r = runGapf(args(kSample, dir_ / "a-file") + " --frame-step 20 --allow-unobserved");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("Not a directory"), std::string::npos) << r.output;
}

TEST_F(Hardening, DetectLeavesNoSummaryAfterAFatalError) {
  fs::create_directories(dir_ / "junk");
  std::ofstream(dir_ / "junk/a.jpg") << "not a jpeg";
  std::ofstream(dir_ / "junk/b.png") << "not a png";
  const CliResult r = runGapf("detect --model " + kModel.string() + " --input " + (dir_ / "junk").string() + " --out " +
                              (dir_ / "det").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "det/summary.json"));
  EXPECT_TRUE(leftovers(dir_).empty());
}

// A full disk: a small tmpfs (needs root to mount; skipped otherwise). Exit 4 (README "Exit
// codes"), the OS reason in the message, no temporary left, and gapf run leaves the sequence
// absent rather than map.bt without its .classes.
TEST_F(Hardening, AFullDiskExitsFourAndLeavesNothingHalfWritten) {
  if (::geteuid() != 0) GTEST_SKIP() << "not root: cannot mount a small tmpfs to fill (run the suite as root to test a full disk)";
  const fs::path mnt = dir_ / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=48k") != 0)
    GTEST_SKIP() << "mount -t tmpfs failed (" << std::strerror(errno) << "): no full-disk test in this container";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  {  // fill it up to a few KB
    std::ofstream fill(mnt / "filler", std::ios::binary);
    const std::string block(1024, 'x');
    for (int i = 0; i < 44; ++i) fill << block;
  }
  // gapf plan's path.json (with --tree: far more than the room left).
  const CliResult p = runGapf("plan --scenario " + kScenario.string() + " --tree --out " + (mnt / "path.json").string());
  EXPECT_EQ(p.exit_code, 4) << p.output;
  EXPECT_NE(p.output.find("No space left on device"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find((mnt / "path.json").string()), std::string::npos) << p.output;
  EXPECT_FALSE(fs::exists(mnt / "path.json"));
  // gapf run: the map does not fit; the sequence is absent, not half there.
  const CliResult r = runGapf(args(kSample, mnt / "out") + " --frame-step 20 --allow-unobserved");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(mnt / "out/flight-01"));
  EXPECT_TRUE(leftovers(mnt).empty()) << leftovers(mnt).front();
}
