#pragma once
// A real-scale sample (data/README-real-scale.md) end to end: rendered by `gapf-render real-scale`
// from its seed, run through `gapf run` (MP4 + noisy DJI SRT, the default consumer-DJI noise
// model), judged by the independent checker against its truth. Shared by the CI-sized line
// (test_real_scale_sample.cpp) and the full 500 m line (test_real_scale_benchmark.cpp).
#include "gapf_cli.hpp"
#include "quoted_figure.hpp"
#include "sample_run.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace gapf::testing {

struct RealScaleCase {
  std::string label;          // printed with the figures
  std::uint64_t seed = 21;    // gapf-render real-scale --seed
  int frames = 150;           // --frames
  double length_m = 500.0;    // --length
  std::filesystem::path rendered;  // an already rendered sample (skips the render), or empty
};

struct RealScaleResult {
  nlohmann::json path;        // out/flight-02/path.json
  RecallScore score;          // true obstacles in view found within 4 m (or their size)
  PathCheck check;            // the path against the true world
  std::size_t fused = 0;      // fused obstacles
};

// Runs `command` (through sh, exec'd so the rusage is the program's own); exit code and peak RSS.
struct Measured {
  int exit_code = -1;
  long max_rss_kb = 0;
  std::string output;
};
inline Measured runMeasured(const std::string& command, const std::filesystem::path& log) {
  Measured r;
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + command + " >" + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (pid > 0 && wait4(pid, &status, 0, &ru) == pid) {
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.max_rss_kb = ru.ru_maxrss;
  }
  r.output = slurp(log);
  return r;
}

// Renders (unless c.rendered is set), runs and scores one real-scale sample; prints the figures
// (peak RSS and frames per second are measurements only: the machine's load sets them). Fatal
// failures when a program fails or writes no path; the caller asserts the figures.
inline void runRealScale(const RealScaleCase& c, const std::filesystem::path& tmp, RealScaleResult& r) {
  namespace fs = std::filesystem;
  const std::string render_exe = std::string(GAPF_BINARY_DIR) + "/tools/scene/gapf-render";
  const std::string gapf_exe = std::string(GAPF_BINARY_DIR) + "/pipeline/gapf";
  ASSERT_TRUE(fs::exists(kModel)) << kModel;
  fs::path sample = tmp / "flight-02";
  if (!c.rendered.empty()) {
    sample = c.rendered;
  } else {
    const Measured render = runMeasured(render_exe + " real-scale --out " + sample.string() + " --seed " + std::to_string(c.seed) + " --frames " + std::to_string(c.frames) +
                                            " --length " + std::to_string(c.length_m) + " --threads 2",
                                        tmp / "render.log");
    ASSERT_EQ(render.exit_code, 0) << render.output;
    std::printf("[ figures  ] %s sample rendered, peak RSS %.0f MB\n", c.label.c_str(), render.max_rss_kb / 1024.0);
  }
  const fs::path out = tmp / "out";
  const Measured run = runMeasured(gapf_exe + " run --input " + (sample / "flight-02.mp4").string() + " --model " + kModel.string() +
                                       " --mission " + (sample / "mission.json").string() + " --out " + out.string() + " --quiet",
                                   tmp / "run.log");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream pj(out / "flight-02/path.json");
  ASSERT_TRUE(pj) << "gapf run wrote no " << (out / "flight-02/path.json");
  r.path = nlohmann::json::parse(pj);

  const double n = r.path["sequence"]["frames_used"].get<double>();
  const auto& t = r.path["timing"];
  std::printf("[ figures  ] %s gapf run: %d frames, peak RSS %.0f MB; %.2f frames/s overall = detect %.2f, mapping %.1f, "
              "planning %.1f frames/s (%.1f s, %.2f s, %.2f s)\n",
              c.label.c_str(), static_cast<int>(n), run.max_rss_kb / 1024.0, t["frames_per_second"].get<double>(),
              n / t["detect_s"].get<double>(), n / t["mapping_s"].get<double>(), n / t["planning_s"].get<double>(),
              t["detect_s"].get<double>(), t["mapping_s"].get<double>(), t["planning_s"].get<double>());

  const auto truth = sceneGroundTruth(sample / "truth");
  const nlohmann::json& fused = r.path["obstacles"];
  r.fused = fused.size();
  // Matched within 4 m (the noise moves everything: 2 sigma of the pose error) or the object's size.
  r.score = scoreRecall(truth, objectsInView(sample / "truth"), fused, 4.0);
  std::printf("[ figures  ] %s: %d of %zu objects in view found (recall %.2f), %zu fused obstacles, median position error %.2f m\n",
              c.label.c_str(), r.score.found, r.score.in_view, r.score.recall, r.fused, r.score.median_error_m);
  r.check = checkAgainstTruth(truth, r.path, 0.05);
  std::printf("[ figures  ] %s path: %s, %.1f m (straight %.1f m), clearance to the true world %.2f m\n", c.label.c_str(),
              r.path["status"].get<std::string>().c_str(), r.path["length_m"].get<double>(),
              r.path["straight_line_m"].get<double>(), r.check.min_clearance);
}

// The properties both lines assert, whatever their quoted figures: every frame used, the accuracy
// bar (recall >= 0.85, median fused error <= 2 m), and an exact path that keeps the safety radius
// from the true world.
inline void expectSafeRealScaleRun(const RealScaleResult& r, int frames) {
  EXPECT_GE(r.path["sequence"]["frames_used"].get<int>(), frames);
  EXPECT_GE(r.score.recall, 0.85);
  EXPECT_LE(r.score.median_error_m, 2.0);
  EXPECT_EQ(r.path["status"], "exact");
  EXPECT_TRUE(r.check.ok) << "clearance to the true obstacles " << r.check.min_clearance;
}

// The figures data/README-real-scale.md quotes for one line, each to its tolerance; `line` is how
// the README's figures name it ("" for the full line, "200 m line, ").
struct QuotedRealScale {
  std::string line;
  int found = 0;
  std::size_t in_view = 0;
  double median_error_m = 0.0, median_error_tolerance = 0.0;
  double length_m = 0.0, length_tolerance = 0.0;
  double clearance_m = 0.0, clearance_tolerance = 0.0;
};

inline void expectQuotedFigures(const RealScaleResult& r, const QuotedRealScale& q) {
  const std::string readme = "data/README-real-scale.md: ";
  EXPECT_EQ(r.score.found, q.found) << readme << q.found << " of " << q.in_view << " found";
  EXPECT_EQ(r.score.in_view, q.in_view) << readme << q.in_view << " in view";
  EXPECT_TRUE(quotedFigure(r.score.median_error_m, q.median_error_m, q.median_error_tolerance, readme + q.line + "median fused error [m]"));
  EXPECT_TRUE(quotedFigure(r.path["length_m"].get<double>(), q.length_m, q.length_tolerance, readme + q.line + "path length [m]"));
  EXPECT_TRUE(quotedFigure(r.check.min_clearance, q.clearance_m, q.clearance_tolerance, readme + q.line + "clearance to the truth [m]"));
}

// A fresh folder per line (dir_), removed afterwards.
class RealScaleSample : public TempDirTest {
 protected:
  RealScaleSample() : TempDirTest("gapf-real-scale-") {}
  // Runs the line; then what every line must show (expectSafeRealScaleRun) and its quoted figures.
  void expectLine(const RealScaleCase& c, const QuotedRealScale& q) {
    RealScaleResult r;
    runRealScale(c, dir_, r);
    if (HasFatalFailure()) return;
    expectSafeRealScaleRun(r, c.frames);
    expectQuotedFigures(r, q);
  }
};

}  // namespace gapf::testing
