// The one declaration of gapf run's own settings (run_params.hpp): key, range, doc. The docs are
// the options' help texts (cli_params.hpp).
#include "gapf/pipeline/run_params.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/mapping/params.hpp"
#include "gapf/planning/planners.hpp"

#include <nlohmann/json.hpp>

#include <limits>

namespace gapf::pipeline {

void visitParams(ParamVisitor& v, ThinningConfig& c) {
  v("tolerance", c.tolerance, Range{0.0, 1000.0}, "Thinning tolerance [m] (Ramer-Douglas-Peucker, obstacle-checked)");
  v("keep_clearance", c.keep_clearance,
    "a replacing segment keeps the replaced waypoints' clearance within the tolerance (never below the safety radius)");
}

void visitParams(ParamVisitor& v, ExportConfig& c) {
  v("thin", c.thin, "thin the waypoints (pipeline/README-export.md \"Waypoint thinning\")");
  v("thinning", c.thinning, "the thinning (pipeline/README-export.md)");
  v("cruise_speed", c.cruise_speed, Range{0.0, 1000.0, true}, ".plan cruiseSpeed [m/s]");
  v("hover_speed", c.hover_speed, Range{0.0, 1000.0, true}, ".plan hoverSpeed [m/s]");
  v("allow_partial", c.allow_partial,
    "Export a path whose status is not exact (partial, too_few_frames, unobserved, ...), marked partial");
}

void visitParams(ParamVisitor& v, PlotConfig& c) {
  v("size_px", c.size_px, Range{100.0, 8000.0}, "[px] longer side of the plot area");
  v("tree", c.draw_tree, "draw the RRT tree (a document planned with --tree holds it)");
  v("threat", c.draw_threat_zones, "draw the threat zones");
}

void visitParams(ParamVisitor& v, PlanConfig& c) {
  v.choice("planner", c.planner, planning::plannerNames(), "Planner");
  v("seed", c.seed, kAnyNumber, "Random seed");
  v("time_limit_s", c.time_limit_s, Range{0.0, std::numeric_limits<double>::infinity(), true, "inf: no limit", true},
    "Planning time budget in seconds");
}

PlanConfig planConfigOf(const planning::Scenario& s) { return {s.planner, s.seed, s.stop.time_limit_s}; }

void applyPlanConfig(const PlanConfig& p, planning::Scenario& s) {
  s.planner = p.planner;
  s.seed = p.seed;
  s.stop.time_limit_s = p.time_limit_s;
}

ConfigFile loadConfigFile(const std::filesystem::path& path) {
  std::string text = readFile(path, "config");
  const std::string source = path.string();
  ConfigFile c;
  // The detector's section is the detector's to read; the rest, and any JSON error, mapping's.
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.contains("detect")) {
    detect::readDetectorConfig(j["detect"], source, "detect", c.detector);
    j.erase("detect");
    text = j.dump();
  }
  c.mapping = mapping::parseMappingConfig(text, source);
  return c;
}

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
  v("hfov_deg", c.hfov_deg, Range{0.0, 179.0, true}, "Horizontal field of view [deg], when there is no camera file");
  v("frame_step", c.frame_step, Range{1.0, 1e6}, "Use every k-th frame (the same as --keyframes step:K)");
  v("read_ahead", c.read_ahead, Range{0.0, 64.0},
    "Decoded frames read ahead by a reader thread while the detector runs (0: none; same outputs)");
  v("video_fps", c.video_fps, Range{0.0, 1e4, false, "0: the video's own rate"}, "Frame rate mapping video frames to telemetry time");
  v("bounds_margin_m", c.bounds_margin_m, Range{0.0, 1e4}, "[m] the planning volume's margin around obstacles, cameras, start and goal");
  v("coverage", c.coverage, "README \"Coverage\"");
}

std::string runSettingsMarkdown() {
  return generatedTableNote("pipeline/src/run_params.cpp", "pipeline", "run_params") + paramTableHeader("key") + paramTableRows(RunConfig{});
}

}  // namespace gapf::pipeline
