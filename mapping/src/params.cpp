// The one declaration of every mapping setting (params.hpp): key, range, doc. The order of the
// lines is the order the JSON reader checks them in, and the README table's.
#include "gapf/mapping/params.hpp"

#include <limits>

namespace gapf::mapping {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range kEdges{0.0, 4.0};
constexpr Range kDegrees90{0.0, 90.0};
constexpr Range kPitch{-90.0, 90.0};
constexpr Range kHeading{-360.0, 360.0};
constexpr Range kRoll{-180.0, 180.0};
constexpr Range kOff{0.0, kInf, false, "0: off"};

// Eq. 7's settings sit in the "fusion" object (the map's threat distances; gapf run plans with them too).
void visitThreat(ParamVisitor& v, ThreatConfig& c) {
  v("rho0", c.rho0, kPositive, "[m] base threat distance rho0 of Eq. 7, Table 3");
  v("tau_floor", c.tau_floor, kFraction, "Eq. 7: the confidence tau is clamped to [tau_floor, 1]");
  v("eta", c.eta, kPositive, "Eq. 6-7 class factor eta_k");
}
}  // namespace

void visitParams(ParamVisitor& v, LiftConfig& c) {
  v("ground_z", c.ground_z, kAnyNumber, "[m] flat ground height in W");
  v("max_range_m", c.max_range_m, kPositive, "[m] boxes whose foot lies further from the camera (horizontally) are rejected");
  v("min_ray_depression", c.min_ray_depression, kUnitInterval,
    "sine of the depression angle below which a ray never reaches usable ground (rejected)");
  v("min_top_ray_angle_deg", c.min_top_ray_angle_deg, kDegrees90,
    "[deg] the far box edge gives the height only when its ray is at least this far from vertical (else the class default)");
  v("max_height_m", c.max_height_m, kPositive, "[m] a measured height above this is replaced by the class default");
  v("default_height_m", c.default_height_m, kPositive, "[m] class heights where the view gives none");
  v("min_radius_m", c.min_radius_m, kPositive, "[m] smallest obstacle radius");
  v("min_box_px", c.min_box_px, kNonNegative, "[px] smaller boxes are rejected");
  v("border_margin_px", c.border_margin_px, kNonNegative, "[px] a box edge this close to the image border is cut");
  v("reject_truncated_foot", c.reject_truncated_foot, "reject a box whose foot edge the image border cut");
  v("min_uncut_edges", c.min_uncut_edges, kEdges, "fewer box edges inside the image leave the shape undetermined: rejected");
  v("reject_building_side_cut", c.reject_building_side_cut,
    "reject a building cut at a side; false: map the part in view, flagged truncated");
  v("partial_building_min_uncut_edges", c.partial_building_min_uncut_edges, kEdges,
    "such a partial building needs its foot edge and this many edges in all inside the image");
  v("tree_canopy_aspect", c.tree_canopy_aspect, Range{0.0, 2.0, true}, "tree crown vertical / horizontal semi-axis (1: a sphere)");
  v("tree_clear_height_m", c.tree_clear_height_m, kNonNegative,
    "[m] prior clear height under a crown that hides its trunk's foot");
  v("tree_clear_height_weight", c.tree_clear_height_weight, kNonNegative, "[px per m] weight of that prior in the fit");
  v("tree_max_clear_height_m", c.tree_max_clear_height_m, kNonNegative, "[m] a clear height above this is penalised as implausible");
  v("refine", c.refine, "least-squares shape fit of the projected box (README \"Lifting\")");
  v("refine_iterations", c.refine_iterations, kNonNegative, "iterations of that fit");
  v("refine_max_rms_px", c.refine_max_rms_px, kPositive, "[px] a worse fit falls back to the direct estimate");
}

void visitParams(ParamVisitor& v, PoseNoise& c) {
  v("gps_sigma_m", c.gps_sigma_m, Range{0.0, 1000.0}, "[m] horizontal GPS error of the telemetry, 1 sigma per axis (consumer DJI)");
  v("heading_sigma_deg", c.heading_sigma_deg, Range{0.0, 180.0}, "[deg] camera heading error of the telemetry, 1 sigma (consumer DJI)");
  v("altitude_sigma_m", c.altitude_sigma_m, Range{0.0, 1000.0}, "[m] height error of the telemetry, 1 sigma");
}

void visitParams(ParamVisitor& v, UncertaintyModel& c) {
  visitParams(v, c.pose);
  v("lift_sigma_m", c.lift_sigma_m, kNonNegative, "[m] lifting error of one view, constant part (1 sigma per axis)");
  v("lift_sigma_per_m", c.lift_sigma_per_m, kNonNegative, "lifting error of one view per metre of range");
  v("interval_sigmas", c.interval_sigmas, kNonNegative, "height interval of a measured top: +- this many sigma_v");
  v("top_above_m", c.top_above_m, kNonNegative, "[m] what a view systematically misses above a measured top");
  v("top_below_m", c.top_below_m, kNonNegative, "[m] ... and below it");
  v("default_height_lower_m", c.default_height_lower_m, kNonNegative, "[m] lower end of a class-default height's interval");
  v("default_height_upper_m", c.default_height_upper_m, kNonNegative, "[m] upper end of a class-default height's interval");
}

void visitParams(ParamVisitor& v, ParallaxConfig& c) {
  v("enabled", c.enabled, "fit near-nadir building views from several positions as one box");
  v("max_off_nadir_deg", c.max_off_nadir_deg, kDegrees90, "[deg] every view's optical axis within this of straight down");
  v("min_views", c.min_views, Range{2.0, kInf}, "views the fit needs");
  v("min_baseline_ratio", c.min_baseline_ratio, kNonNegative, "largest horizontal distance between the views / their height above the object");
  v("max_rms_px", c.max_rms_px, kPositive, "[px] a worse fit keeps the views' own estimate");
  v("border_px", c.border_px, kNonNegative, "[px] box edges this close to the image border are left out");
  v("max_relative_sigma", c.max_relative_sigma, kPositive, "sigma of the fitted height / the height, at most");
  v("iterations", c.iterations, kNonNegative, "Levenberg-Marquardt iterations of the fit");
  v("robust_scale_px", c.robust_scale_px, kPositive, "[px] scale of the fit's Cauchy loss; an edge more than 3 scales off is an outlier");
  v("max_outlier_share", c.max_outlier_share, Range{0.0, 1.0}, "share of the fit's edges that may be outliers, at most");
  v("roof_units_m", c.roof_units_m, kNonNegative, "[m] a fitted top's interval reaches this far above it: roof units no box edge shows");
}

void visitParams(ParamVisitor& v, FusionConfig& c) {
  v("gate_base_m", c.gate_base_m, kNonNegative, "[m] association gate = gate_base_m + gate_size_factor (r_track + r_obs) + gate_range_factor range");
  v("gate_size_factor", c.gate_size_factor, kNonNegative, "see gate_base_m");
  v("gate_range_factor", c.gate_range_factor, kNonNegative, "see gate_base_m");
  v("min_observations", c.min_observations, kAtLeastOne, "tracks seen fewer times are dropped");
  v("truncated_weight", c.truncated_weight, kFraction, "weight factor of observations the image border cut");
  v("range_scale_m", c.range_scale_m, kOff, "[m] weight factor 1 / (1 + (range / range_scale_m)^2)");
  v("confidence_top_k", c.confidence_top_k, kAtLeastOne, "fused confidence = mean of the k highest");
  v("id_prefix", c.id_prefix, "obstacle ids: prefix + 4 digits, in order of first sighting");
  v("outlier_mads", c.outlier_mads, kPositive, "feet further than max(outlier_mads x MAD, outlier_floor_m) from the median are left out");
  v("outlier_floor_m", c.outlier_floor_m, kNonNegative, "[m] see outlier_mads");
  v("part_box_share", c.part_box_share, Range{0.0, 1.0, false, "0: off"},
    "near nadir, a building box with this share of its area inside a larger one of the frame is a part of it; a track of only such boxes is left out; "
    "fitted building footprints overlapping by it are one building (0: off)");
  visitThreat(v, c.threat);
  visitParams(v, c.uncertainty);
  v("parallax", c.parallax, "heights from parallax (README \"Fusion\")");
}

void visitParams(ParamVisitor& v, AttitudeDefaults& c) {
  v("heading_deg", c.heading_deg, kHeading, "[deg] camera heading where the telemetry has none (0: north)");
  v("pitch_deg", c.pitch_deg, kPitch, "[deg] camera pitch where the telemetry has none (-90: nadir)");
  v("roll_deg", c.roll_deg, kRoll, "[deg] camera roll where the telemetry has none");
}

void visitParams(ParamVisitor& v, SrtConfig& c) {
  v("allow_truncated_last_block", c.allow_truncated_last_block, "an incomplete last block is skipped; false: an error");
  v("skip_no_fix", c.skip_no_fix, "blocks without a GPS fix are skipped; false: errors");
  v("skip_bad_blocks", c.skip_bad_blocks, "blocks with a broken field are skipped and listed; false: the error is fatal");
  v("altitude_m", c.altitude_m, kNonNegative, "[m] height above the ground for every block (replaces the file's)");
}

void visitParams(ParamVisitor& v, ResolveConfig& c) {
  v("heading_from_track", c.heading_from_track, "where the telemetry has no heading, take the direction of flight");
  v("track_min_displacement_m", c.track_min_displacement_m, kPositive, "[m] the course needs at least this horizontal displacement");
}

void visitParams(ParamVisitor& v, InflationConfig& c) {
  v("k_sigma", c.k_sigma, Range{0.0, 100.0}, "the path keeps safety radius + k sigma_h from each obstacle's estimate");
  v("use_top_bound", c.use_top_bound, "raise each obstacle's top to its upper bound for planning");
}

void visitParams(ParamVisitor& v, MappingConfig& c) {
  v("lift", c.lift, "lifting detections to 3D (README \"Lifting\")");
  v("fusion", c.fusion, "fusing observations across frames (README \"Fusion\", \"Uncertainty\")");
  v("attitude", c.attitude, "camera angles where the telemetry lacks them");
  v("srt", c.srt, "the DJI SRT reader");
  v("resolve", c.resolve, "headings from the direction of flight");
  // Below 1 cm OctoMap's 2^16 keys per axis address only +-328 m around the home point and a
  // flight's map grows past memory; above 10 m a voxel swallows the obstacles it is to keep.
  v.object("octomap", "map.bt", [&c](ParamVisitor& o) {
    o("resolution_m", c.octomap_resolution_m, Range{kMinOctomapResolutionM, kMaxOctomapResolutionM}, "[m] voxel size of map.bt");
  });
}

std::string mappingSettingsMarkdown() {
  return generatedTableNote("mapping/src/params.cpp", "mapping", "config") + paramTableHeader("key (in `--config`)") +
         paramTableRows(MappingConfig{});
}

}  // namespace gapf::mapping
