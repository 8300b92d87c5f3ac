#include "gapf/common/input_error.hpp"
#include "gapf/mapping/config.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace gapf::mapping {

void validate(const MappingConfig& c) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(std::string("mapping config: ") + name + " must be positive");
  };
  auto nonneg = [](double v, const char* name) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw InputError(std::string("mapping config: ") + name + " must be >= 0");
  };
  if (!std::isfinite(c.lift.ground_z)) throw InputError("mapping config: lift.ground_z must be finite");
  positive(c.lift.max_range_m, "lift.max_range_m");
  nonneg(c.lift.min_ray_depression, "lift.min_ray_depression");
  nonneg(c.lift.min_top_ray_angle_deg, "lift.min_top_ray_angle_deg");
  positive(c.lift.max_height_m, "lift.max_height_m");
  positive(c.lift.min_radius_m, "lift.min_radius_m");
  nonneg(c.lift.min_box_px, "lift.min_box_px");
  nonneg(c.lift.border_margin_px, "lift.border_margin_px");
  positive(c.lift.refine_max_rms_px, "lift.refine_max_rms_px");
  if (!(c.lift.tree_canopy_aspect > 0.0 && c.lift.tree_canopy_aspect <= 2.0))
    throw InputError("mapping config: lift.tree_canopy_aspect must be in (0, 2]");
  if (c.lift.refine_iterations < 0) throw InputError("mapping config: lift.refine_iterations must be >= 0");
  for (double h : c.lift.default_height_m) positive(h, "lift.default_height_m");
  nonneg(c.fusion.gate_base_m, "fusion.gate_base_m");
  nonneg(c.fusion.gate_size_factor, "fusion.gate_size_factor");
  nonneg(c.fusion.gate_range_factor, "fusion.gate_range_factor");
  if (c.fusion.min_observations < 1) throw InputError("mapping config: fusion.min_observations must be >= 1");
  if (!(c.fusion.truncated_weight > 0.0 && c.fusion.truncated_weight <= 1.0))
    throw InputError("mapping config: fusion.truncated_weight must be in (0, 1]");
  if (c.lift.min_uncut_edges < 0 || c.lift.min_uncut_edges > 4)
    throw InputError("mapping config: lift.min_uncut_edges must be in [0, 4]");
  if (c.lift.partial_building_min_uncut_edges < 0 || c.lift.partial_building_min_uncut_edges > 4)
    throw InputError("mapping config: lift.partial_building_min_uncut_edges must be in [0, 4]");
  nonneg(c.fusion.uncertainty.pose.gps_sigma_m, "fusion.gps_sigma_m");
  nonneg(c.fusion.uncertainty.pose.heading_sigma_deg, "fusion.heading_sigma_deg");
  nonneg(c.fusion.uncertainty.pose.altitude_sigma_m, "fusion.altitude_sigma_m");
  nonneg(c.fusion.uncertainty.lift_sigma_m, "fusion.lift_sigma_m");
  nonneg(c.fusion.uncertainty.lift_sigma_per_m, "fusion.lift_sigma_per_m");
  nonneg(c.fusion.uncertainty.interval_sigmas, "fusion.interval_sigmas");
  if (c.fusion.confidence_top_k < 1) throw InputError("mapping config: fusion.confidence_top_k must be >= 1");
  positive(c.fusion.threat.rho0, "fusion.rho0");
  if (!(c.fusion.threat.tau_floor > 0.0 && c.fusion.threat.tau_floor <= 1.0))
    throw InputError("mapping config: fusion.tau_floor must be in (0, 1]");
  if (c.attitude.pitch_deg < -90.0 || c.attitude.pitch_deg > 90.0)
    throw InputError("mapping config: attitude.pitch_deg must be in [-90, 90]");
  positive(c.resolve.track_min_displacement_m, "resolve.track_min_displacement_m");
  // Below 1 cm OctoMap's 2^16 keys per axis address only +-328 m around the home point and a
  // flight's map grows past memory; above 10 m a voxel swallows the obstacles it is to keep.
  if (!(c.octomap_resolution_m >= kMinOctomapResolutionM && c.octomap_resolution_m <= kMaxOctomapResolutionM))
    throw InputError("mapping config: octomap.resolution_m must be in [0.01, 10] m, got " + [&] {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", c.octomap_resolution_m);
      return std::string(buf);
    }());
}

}  // namespace gapf::mapping
