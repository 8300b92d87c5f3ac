// The real-scale sample as CI runs it (data/README-real-scale.md, "In CI"): the same generator,
// camera, frame spacing, telemetry noise, MP4 + noisy DJI SRT and checks as the full 500 m line
// (test_real_scale_benchmark.cpp), on a 200 m line of 60 frames (seed 22). The renderer's cost per
// frame grows with the world's length, so this costs about a seventh of the full run.
#include "real_scale_run.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace gapf::testing;

TEST_F(RealScaleSample, ShortLineEndToEndAgainstItsTruth) {
  // The figures data/README-real-scale.md quotes for this run ("In CI").
  expectLine({"real-scale 200 m", 22, 60, 200.0, {}},
             {.line = "200 m line, ", .found = 41, .in_view = 42, .median_error_m = 1.32, .median_error_tolerance = 0.05,
              .length_m = 182.3, .length_tolerance = 1.8, .clearance_m = 3.84, .clearance_tolerance = 0.1});
}
