// `gapf run` end to end through the real executable, on the bundled sample (a rendered flight with
// ground truth) and on small batches cut from it.
#include "gapf_cli.hpp"
#include "independent_checker.hpp"
#include "mini_schema.hpp"
#include "quoted_figure.hpp"
#include "sample_run.hpp"
#include "scene_truth.hpp"

#include "gapf/common/obstacle.hpp"
#include "gapf/pipeline/export.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <vector>
#include <fcntl.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf;

namespace {

const std::string kGapf = std::string(GAPF_BINARY_DIR) + "/pipeline/gapf";

using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)

class RunCli : public gapf::testing::SampleRunTest {
 protected:
  RunCli() : SampleRunTest("gapf-run-") {}

  // A copy of frames [first, first + n) of the sample as its own sequence.
  fs::path cutSequence(const fs::path& batch, const std::string& name, int first, int n) {
    return gapf::testing::cutSample(batch / name, first, n);
  }
  fs::path makeBatch(const std::string& name) {
    const fs::path batch = dir_ / name;
    cutSequence(batch, "seq-a", 0, 4);
    cutSequence(batch, "seq-b", 12, 4);
    cutSequence(batch, "seq-c", 24, 4);
    return batch;
  }
  // --allow-unobserved: a few frames cut from the sample do not observe the mission's whole path
  // (README "Coverage"; test_run_hardening.cpp tests the verdict).
  static std::string runArgs(const fs::path& input, const fs::path& out) {
    return "run --input " + input.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
           " --out " + out.string() + " --no-timings --quiet --allow-unobserved";
  }
  // Every file below `dir` with its bytes, by relative path.
  static std::map<std::string, std::string> snapshot(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = slurp(e.path());
    return files;
  }
};

}  // namespace

// Runs the sample once per test binary and keeps its outputs for the tests below.
class SampleRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = fs::temp_directory_path() / ("gapf-sample-" + std::to_string(::getpid()));
    fs::remove_all(out_);
    result_ = runGapf("run --input " + kSample.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
                      " --out " + out_.string() + " --export plan,geojson");
  }
  static void TearDownTestSuite() { fs::remove_all(out_); }
  static fs::path out_;
  static CliResult result_;
};
fs::path SampleRun::out_;
CliResult SampleRun::result_;

TEST_F(SampleRun, WritesEveryOutputAndAPathValidAgainstTheSchema) {
  ASSERT_TRUE(fs::exists(kModel)) << "the bundled model " << kModel << " is missing";
  ASSERT_EQ(result_.exit_code, 0) << result_.output;
  EXPECT_NE(result_.output.find("frames/s"), std::string::npos) << result_.output;
  const fs::path seq_out = out_ / "flight-01";
  EXPECT_TRUE(fs::exists(seq_out / "map.bt"));
  EXPECT_TRUE(fs::exists(seq_out / "path.plan"));
  EXPECT_TRUE(fs::exists(seq_out / "path.geojson"));
  const json path = readJson(seq_out / "path.json");
  const gapf::testing::MiniSchema schema(readJson(fs::path(GAPF_SOURCE_DIR) / "pipeline/path.schema.json"));
  const auto errors = schema.validate(path);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(path["status"], "exact") << path["message"];
  EXPECT_EQ(path["sequence"]["frames_used"], 40);
  EXPECT_EQ(path["sequence"]["frames_skipped"], 0);
  EXPECT_TRUE(path.contains("home"));
  EXPECT_TRUE(path["start"].contains("wgs84"));
  EXPECT_GT(path["timing"]["frames_per_second"].get<double>(), 0.0);
  std::printf("[ figures  ] sample: %.2f frames/s (detect %.2f s, mapping %.2f s, planning %.3f s)\n",
              path["timing"]["frames_per_second"].get<double>(), path["timing"]["detect_s"].get<double>(),
              path["timing"]["mapping_s"].get<double>(), path["timing"]["planning_s"].get<double>());
  // The path keeps the safety radius from the obstacles it was planned against (read back by
  // the path-document reader that gapf export and gapf view use).
  std::vector<gapf::Obstacle> fused;
  for (const auto& o : pipeline::parsePathDocument(path, (seq_out / "path.json").string()).obstacles) fused.push_back(o.obstacle);
  const std::vector<planning::Waypoint> waypoints = gapf::testing::waypointsOf(path);
  const gapf::Aabb bounds = gapf::testing::boundsOf(path);
  // README.md ("gapf run") quotes the ceiling: the highest obstacle top's upper bound plus 5 m.
  EXPECT_TRUE(gapf::testing::quotedFigure(bounds.max.z(), 28.86, 0.05, "README.md: the sample's planning ceiling [m]"));
  EXPECT_EQ(path["coverage"]["path_unobserved_fraction"].get<double>(), 0.0)
      << "README.md (Coverage): the sample's path lies wholly over observed ground";
  // ... plus the map margin, now 0 by default: each obstacle's uncertainty replaces it,
  // recorded per obstacle and never negative.
  EXPECT_EQ(path["map_margin_m"].get<double>(), 0.0);
  EXPECT_EQ(path["uncertainty"]["k_sigma"].get<double>(), 2.0);
  for (const auto& o : path["obstacles"]) {
    EXPECT_GE(o["uncertainty"]["sigma_h_m"].get<double>(), 1.5) << o["id"];  // at least the default GPS sigma
    EXPECT_LE(o["uncertainty"]["height_bounds_m"][0].get<double>(), o["uncertainty"]["height_bounds_m"][1].get<double>());
    EXPECT_GE(o["inflation"]["horizontal_m"].get<double>(), 0.0);
  }
  const double kept = path["safety_radius_m"].get<double>() + path["map_margin_m"].get<double>();
  const auto check = gapf::testing::checkPath(fused, bounds, waypoints, kept);
  EXPECT_TRUE(check.ok) << "clearance to the mapped obstacles " << check.min_clearance << " < " << kept;
}

// The accuracy bar (README): recall of the true obstacles in the camera's view, the fused position
// error, and the path against the ground-truth world with the safety radius.
TEST_F(SampleRun, AgainstGroundTruthRecallPositionErrorAndClearance) {
  ASSERT_EQ(result_.exit_code, 0) << result_.output;
  const fs::path seq_out = out_ / "flight-01";
  const json path = readJson(seq_out / "path.json");
  // Recall of the true obstacles in the camera's view, and the fused position error.
  const auto truth = gapf::testing::sceneGroundTruth(kSample);
  const json fused = readJson(seq_out / "obstacles.json").at("obstacles");
  // Matched when the estimate's foot lies within 3 m (or the object's own size) of the truth.
  const auto score = gapf::testing::scoreRecall(truth, gapf::testing::objectsInView(kSample), fused, 3.0);
  for (const std::string& id : score.missed)
    std::printf("[ figures  ] missed %s (%s)\n", id.c_str(), std::string(toString(truth.at(id).cls)).c_str());
  std::printf("[ figures  ] sample: %d of %zu objects in view found (recall %.2f), %zu fused obstacles, median position error %.2f m\n",
              score.found, score.in_view, score.recall, fused.size(), score.median_error_m);
  EXPECT_GE(score.recall, 0.9);
  EXPECT_LE(score.median_error_m, 1.0);

  // The path against the ground-truth world, by the independent checker.
  const auto check = gapf::testing::checkAgainstTruth(truth, path);
  std::printf("[ figures  ] sample path: %.2f m, clearance to the ground truth %.3f m\n", path["length_m"].get<double>(), check.min_clearance);
  EXPECT_TRUE(check.ok) << "clearance to the true obstacles " << check.min_clearance;
  // The figures README.md ("Uncertainty instead of a flat map margin") and mapping/README.md
  // quote for this run; path figures within 1 % (length) and 0.1 m (clearance).
  using gapf::testing::quotedFigure;
  EXPECT_TRUE(quotedFigure(path["length_m"].get<double>(), 71.84, 0.72, "README.md: the sample's path length [m]"));
  EXPECT_TRUE(quotedFigure(check.min_clearance, 2.92, 0.1, "README.md: the sample path's clearance to the truth [m]"));
}

TEST_F(RunCli, ShardsTogetherEqualTheWholeBatch) {
  const fs::path batch = makeBatch("batch");
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "whole")).exit_code, 0);
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "shards") + " --shard 1/2").exit_code, 0);
  const auto half = snapshot(dir_ / "shards");
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "shards") + " --shard 2/2").exit_code, 0);
  const auto whole = snapshot(dir_ / "whole");
  const auto both = snapshot(dir_ / "shards");
  EXPECT_LT(half.size(), both.size());  // shard 1 alone did not do it all
  EXPECT_EQ(whole, both);
  EXPECT_TRUE(whole.count("seq-a/path.json") && whole.count("seq-b/path.json") && whole.count("seq-c/path.json"));
}

TEST_F(RunCli, KillDashNineThenRerunEqualsAnUninterruptedRun) {
  const fs::path batch = makeBatch("batch");
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "reference")).exit_code, 0);
  const auto reference = snapshot(dir_ / "reference");

  const fs::path out = dir_ / "killed";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string args = runArgs(batch, out);
    execl("/bin/sh", "sh", "-c", (kGapf + " " + args + " >/dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it as soon as the first sequence is complete (mid-batch), or after 60 s at the latest.
  for (int i = 0; i < 6000 && !fs::exists(out / "seq-a/path.json"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(-pid, SIGKILL);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  system("pkill -9 -f 'gapf run --input .*gapf-run-.*KillDashNine' >/dev/null 2>&1");
  // Whatever the kill left: no half-written output under a final name.
  if (fs::exists(out))
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.is_regular_file() && e.path().filename() == "path.json") {
        EXPECT_NO_THROW(readJson(e.path()));
      }

  ASSERT_EQ(runGapf(runArgs(batch, out)).exit_code, 0);
  const auto rerun = snapshot(out);
  for (const auto& [name, bytes] : rerun) EXPECT_EQ(name.find(".tmp."), std::string::npos) << "left over: " << name;
  EXPECT_EQ(rerun, reference);
}

// SIGTERM mid-batch abandons the current sequence whole, says where it stopped, exits
// 143 (128 + 15); the rerun resumes and ends equal to an uninterrupted run.
TEST_F(RunCli, SigtermThenRerunEqualsAnUninterruptedRun) {
  const fs::path batch = makeBatch("batch");
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "reference")).exit_code, 0);
  const auto reference = snapshot(dir_ / "reference");

  const fs::path out = dir_ / "stopped";
  const fs::path log = dir_ / "stopped.log";
  const pid_t pid = gapf::testing::spawnGapf(runArgs(batch, out), log);  // gapf itself: the signal goes to it
  ASSERT_GE(pid, 0);
  for (int i = 0; i < 6000 && !fs::exists(out / "seq-a/path.json"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "gapf did not exit by itself after SIGTERM";
  const std::string said = slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 143) << said;
  EXPECT_NE(said.find("SIGTERM"), std::string::npos) << said;
  EXPECT_NE(said.find("stopped here"), std::string::npos) << said;
  EXPECT_NE(said.find("resume"), std::string::npos) << said;
  // Complete sequences or none: no staging folder, no temporary, no sequence without path.json.
  for (const auto& e : fs::recursive_directory_iterator(out)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  for (const auto& e : fs::directory_iterator(out)) EXPECT_TRUE(fs::exists(e.path() / "path.json")) << e.path();
  EXPECT_LT(snapshot(out).size(), reference.size());  // it did stop mid-batch

  const CliResult rerun = runGapf(runArgs(batch, out));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_EQ(snapshot(out), reference);
}

TEST_F(RunCli, ACompleteSequenceIsSkippedOnRerun) {
  const fs::path batch = dir_ / "batch";
  cutSequence(batch, "only", 0, 3);
  ASSERT_EQ(runGapf(runArgs(batch, dir_ / "out")).exit_code, 0);
  const auto before = fs::last_write_time(dir_ / "out/only/path.json");
  const CliResult again = runGapf("run --input " + batch.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
                               " --out " + (dir_ / "out").string() + " --no-timings --allow-unobserved");
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.output.find("complete (skipped)"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(dir_ / "out/only/path.json"), before);
}

TEST_F(RunCli, AnUnreadableFrameIsSkippedAndCounted) {
  const fs::path batch = dir_ / "batch";
  const fs::path seq = cutSequence(batch, "broken", 0, 4);
  std::ofstream(seq / "frames/frame_0001.jpg", std::ios::trunc) << "not a jpeg";
  ASSERT_EQ(runGapf(runArgs(seq, dir_ / "out")).exit_code, 0);
  const json path = readJson(dir_ / "out/broken/path.json");
  EXPECT_EQ(path["sequence"]["frames_used"], 3);
  EXPECT_EQ(path["sequence"]["frames_skipped"], 1);
  EXPECT_EQ(path["sequence"]["skipped"][0]["frame"], "frame_0001.jpg");
}

TEST_F(RunCli, NoReadableFrameIsFatal) {
  const fs::path batch = dir_ / "batch";
  const fs::path seq = cutSequence(batch, "dead", 0, 2);
  for (const auto& e : fs::directory_iterator(seq / "frames")) std::ofstream(e.path(), std::ios::trunc) << "x";
  const CliResult r = runGapf(runArgs(seq, dir_ / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no usable frame"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out/dead/path.json"));
}

TEST_F(RunCli, NegativeMarginsAreUsageErrors) {
  for (const char* opt : {"--map-margin", "--safety-radius", "--gps-sigma", "--heading-sigma", "--k-sigma"}) {
    const CliResult r = runGapf(runArgs(kSample, dir_ / "out") + " " + opt + " -1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(std::string(opt) + ": must be a finite number in [0, "), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(RunCli, BadTelemetryNamesTheLine) {
  const fs::path batch = dir_ / "batch";
  const fs::path seq = cutSequence(batch, "nan", 0, 3);
  std::ofstream(seq / "poses.jsonl", std::ios::app) << "{\"frame\":\"frame_0009.jpg\",\"t\":9,\"enu\":[1,NaN,3]}\n";
  const CliResult r = runGapf(runArgs(seq, dir_ / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(":4"), std::string::npos) << r.output;  // the 4th line
  const CliResult missing = runGapf("run --input " + seq.string() + " --model " + kModel.string() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("no start point"), std::string::npos) << missing.output;
}
