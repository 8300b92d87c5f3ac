// The full real-scale sample (data/README-real-scale.md): 150 frames over a 500 m line, rendered
// here from its seed. Labelled "benchmark" (tests/CMakeLists.txt): the README's test command and CI
// leave it out (about 400 s of CPU, most of it rendering) and run the same checks on the 200 m line
// of test_real_scale_sample.cpp; `ctest -L benchmark` runs it.
// GAPF_REAL_SCALE_DIR may name an already rendered full sample (while developing).
#include "real_scale_run.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace gapf::testing;

TEST_F(RealScaleSample, EndToEndAgainstItsTruth) {
  RealScaleCase c{"real-scale", 21, 150, 500.0, {}};
  if (const char* dir = std::getenv("GAPF_REAL_SCALE_DIR")) c.rendered = dir;
  // The figures data/README-real-scale.md and mapping/README.md quote for this run.
  expectLine(c, {.line = "", .found = 87, .in_view = 89, .median_error_m = 1.58, .median_error_tolerance = 0.05,
                 .length_m = 483.1, .length_tolerance = 4.8, .clearance_m = 4.67, .clearance_tolerance = 0.1});
}
