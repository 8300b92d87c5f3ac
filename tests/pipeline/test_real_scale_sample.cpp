// The real-scale sample as CI runs it (data/README-real-scale.md, "In CI"): the same generator,
// camera, frame spacing, telemetry noise, MP4 + noisy DJI SRT and checks as the full 500 m line
// (test_real_scale_benchmark.cpp), on a 200 m line of 60 frames (seed 22). The renderer's cost per
// frame grows with the world's length, so this costs about a seventh of the full run.
#include "quoted_figure.hpp"
#include "real_scale_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace gapf::testing;

TEST(RealScaleSample, ShortLineEndToEndAgainstItsTruth) {
  const fs::path tmp = fs::temp_directory_path() / ("gapf-real-scale-short-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  RealScaleResult r;
  runRealScale({"real-scale 200 m", 22, 60, 200.0, {}}, tmp, r);
  if (HasFatalFailure()) return;

  EXPECT_GE(r.path["sequence"]["frames_used"].get<int>(), 60);
  EXPECT_GE(r.score.recall, 0.85);
  EXPECT_LE(r.score.median_error_m, 2.0);
  EXPECT_EQ(r.path["status"], "exact");
  EXPECT_TRUE(r.check.ok) << "clearance to the true obstacles " << r.check.min_clearance;
  // The figures data/README-real-scale.md quotes for this run ("In CI").
  EXPECT_EQ(r.score.found, 40) << "data/README-real-scale.md: 40 of 42 found";
  EXPECT_EQ(r.score.in_view, 42u) << "data/README-real-scale.md: 42 in view";
  EXPECT_TRUE(quotedFigure(r.score.median_error_m, 1.07, 0.05, "data/README-real-scale.md: 200 m line, median fused error [m]"));
  EXPECT_TRUE(quotedFigure(r.path["length_m"].get<double>(), 189.4, 1.9, "data/README-real-scale.md: 200 m line, path length [m]"));
  EXPECT_TRUE(quotedFigure(r.check.min_clearance, 5.16, 0.1, "data/README-real-scale.md: 200 m line, clearance to the truth [m]"));
  fs::remove_all(tmp);
}
