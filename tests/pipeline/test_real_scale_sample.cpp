// The real-scale sample as CI runs it (data/README-real-scale.md, "In CI"): the same generator,
// camera, frame spacing, telemetry noise, MP4 + noisy DJI SRT and checks as the full 500 m line
// (test_real_scale_benchmark.cpp), on a 200 m line of 60 frames (seed 22). The renderer's cost per
// frame grows with the world's length, so this costs about a seventh of the full run.
#include "quoted_figure.hpp"
#include "real_scale_run.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace gapf::testing;

TEST_F(RealScaleSample, ShortLineEndToEndAgainstItsTruth) {
  RealScaleResult r;
  runRealScale({"real-scale 200 m", 22, 60, 200.0, {}}, dir_, r);
  if (HasFatalFailure()) return;

  expectSafeRealScaleRun(r, 60);
  // The figures data/README-real-scale.md quotes for this run ("In CI").
  EXPECT_EQ(r.score.found, 41) << "data/README-real-scale.md: 41 of 42 found";
  EXPECT_EQ(r.score.in_view, 42u) << "data/README-real-scale.md: 42 in view";
  EXPECT_TRUE(quotedFigure(r.score.median_error_m, 1.32, 0.05, "data/README-real-scale.md: 200 m line, median fused error [m]"));
  EXPECT_TRUE(quotedFigure(r.path["length_m"].get<double>(), 182.3, 1.8, "data/README-real-scale.md: 200 m line, path length [m]"));
  EXPECT_TRUE(quotedFigure(r.check.min_clearance, 3.84, 0.1, "data/README-real-scale.md: 200 m line, clearance to the truth [m]"));
}
