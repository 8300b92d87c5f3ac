// The one declaration of gapf run's own settings (run_params.hpp): key, range, doc. The docs are
// the options' help texts (cli_params.hpp).
#include "gapf/pipeline/run_params.hpp"

#include "gapf/mapping/params.hpp"
#include "gapf/planning/planners.hpp"

#include <limits>
#include <sstream>

namespace gapf::pipeline {

void visitParams(ParamVisitor& v, CoverageConfig& c) {
  v("cell_m", c.cell_m, kPositive, "[m] raster cell of the observed-ground union");
  v("border_samples", c.border_samples, kAtLeastOne, "rays per image side of a frame's footprint polygon");
  v("max_unobserved_fraction", c.max_unobserved_fraction, kUnitInterval,
    "a path with more of its length over unobserved ground fails (status unobserved)");
  v("max_skipped_fraction", c.max_skipped_fraction, kUnitInterval, "more of the frames skipped fails the sequence (status too_few_frames)");
}

void visitParams(ParamVisitor& v, RunConfig& c) {
  v.choice("planner", c.planner, planning::plannerNames(), "The planner (planning/README.md)");
  v("seed", c.seed, kAnyNumber, "Random seed of the planner");
  v("time_limit_s", c.stop.time_limit_s, Range{0.0, 86400.0, true}, "Planning time budget per sequence [s]");
  v("safety_radius", c.safety_radius, Range{0.0, 1000.0}, "UAV safety radius [m]: no path point or segment comes closer to an obstacle");
  v("map_margin_m", c.map_margin_m, Range{0.0, 1000.0},
    "Extra distance [m] the path keeps from mapped obstacles, on top of their uncertainty");
  visitParams(v, c.inflation);
  v("frame_step", c.frame_step, Range{1.0, 1e6}, "Use every k-th frame (the same as --keyframes step:K)");
  v("read_ahead", c.read_ahead, Range{0.0, 64.0},
    "Decoded frames read ahead by a reader thread while the detector runs (0: none; same outputs)");
  v("video_fps", c.video_fps, Range{0.0, 1e4, false, "0: the video's own rate"}, "Frame rate mapping video frames to telemetry time");
  v("bounds_margin_m", c.bounds_margin_m, Range{0.0, 1e4}, "[m] the planning volume's margin around obstacles, cameras, start and goal");
  v("coverage", c.coverage, "README \"Coverage\"");
}

std::string runSettingsMarkdown() {
  std::ostringstream out;
  out << "<!-- Generated from pipeline/src/run_params.cpp by tests/pipeline/test_run_params.cpp; regenerate with\n"
         "     GAPF_WRITE_PARAM_TABLE=1 build/tests/pipeline/pipeline_test_run_params -->\n\n";
  out << ParamTableWriter::kHeader << paramTableRows(RunConfig{});
  return out.str();
}

}  // namespace gapf::pipeline
