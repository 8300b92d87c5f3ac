// The full real-scale sample (data/README-real-scale.md): 150 frames over a 500 m line, rendered
// here from its seed. Labelled "benchmark" (tests/CMakeLists.txt): the README's test command and CI
// leave it out (about 400 s of CPU, most of it rendering) and run the same checks on the 200 m line
// of test_real_scale_sample.cpp; `ctest -L benchmark` runs it.
// GAPF_REAL_SCALE_DIR may name an already rendered full sample (while developing).
#include "quoted_figure.hpp"
#include "real_scale_run.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace gapf::testing;

TEST_F(RealScaleSample, EndToEndAgainstItsTruth) {
  RealScaleCase c{"real-scale", 21, 150, 500.0, {}};
  if (const char* dir = std::getenv("GAPF_REAL_SCALE_DIR")) c.rendered = dir;
  RealScaleResult r;
  runRealScale(c, dir_, r);
  if (HasFatalFailure()) return;

  expectSafeRealScaleRun(r, 150);
  // The figures data/README-real-scale.md and mapping/README.md quote for this run.
  EXPECT_EQ(r.score.found, 87) << "data/README-real-scale.md: 87 of 89 found";
  EXPECT_EQ(r.score.in_view, 89u) << "data/README-real-scale.md: 89 in view";
  EXPECT_TRUE(quotedFigure(r.score.median_error_m, 1.58, 0.05, "data/README-real-scale.md: median fused error [m]"));
  EXPECT_TRUE(quotedFigure(r.path["length_m"].get<double>(), 483.1, 4.8, "data/README-real-scale.md: path length [m]"));
  EXPECT_TRUE(quotedFigure(r.check.min_clearance, 4.67, 0.1, "data/README-real-scale.md: clearance to the truth [m]"));
}
