#pragma once
// All mapping settings in one place, and their JSON form (src/json_adapter.cpp):
//   {"lift": {...LiftConfig fields..., "default_height_m": {"tree": 8, ...}},
//    "fusion": {...FusionConfig fields..., "rho0": 1, "tau_floor": 0.05},
//    "attitude": {"heading_deg": 0, "pitch_deg": -90, "roll_deg": 0},
//    "srt": {"allow_truncated_last_block": true, "skip_no_fix": true, "skip_bad_blocks": true,
//            "altitude_m": 30},
//    "resolve": {"heading_from_track": true, "track_min_displacement_m": 1},
//    "octomap": {"resolution_m": 0.2}}
// Every key optional; unknown keys are errors naming the file and the key. `gapf run --config F`
// loads it (README "Mapping configuration").
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/mapping/telemetry.hpp"

#include <filesystem>
#include <string_view>

namespace gapf::mapping {

// The voxel sizes gapf accepts (validate): OctoMap addresses +-32768 voxels per axis.
constexpr double kMinOctomapResolutionM = 0.01;
constexpr double kMaxOctomapResolutionM = 10.0;

struct MappingConfig {
  LiftConfig lift;
  FusionConfig fusion;
  AttitudeDefaults attitude;  // also copied into srt.defaults and resolve.default_heading_deg
  SrtConfig srt;
  ResolveConfig resolve;
  double octomap_resolution_m = 0.2;
};

// Throws gapf::InputError naming the field for out-of-range values.
void validate(const MappingConfig& c);

MappingConfig parseMappingConfig(std::string_view text, std::string_view source);
MappingConfig loadMappingConfig(const std::filesystem::path& path);

}  // namespace gapf::mapping
