#pragma once
// The camera track as an output: what the telemetry said for every frame used, beside
// path.json as track.csv and track.geojson, and `gapf telemetry` (a pose file or SRT alone, as
// CSV, GeoJSON or KML). Also the telemetry facts path.json records ("telemetry": dialect, blocks
// skipped, altitude reference, angle sources).
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/telemetry.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gapf::pipeline {

struct TrackRow {
  int frame_index = 0;
  std::string frame;        // image name, "video#i", or the block / record number for `gapf telemetry`
  mapping::FramePose pose;  // resolved (p_W set)
};

// How telemetry is read for `gapf run` and `gapf telemetry`.
struct TelemetrySettings {
  std::optional<double> altitude_m;                   // --altitude: height above ground for every frame (SRT)
  std::optional<mapping::AttitudeDefaults> attitude;  // --pose beside telemetry: the angles it lacks
  // The rest of the SRT reader's settings and the default angles (gapf run --config's "srt" and
  // "attitude"); altitude_m and attitude above win over its altitude_m and defaults.
  mapping::SrtConfig srt{};
  // --home gave the ground's altitude (photos with only sea-level altitudes can then be placed).
  bool ground_altitude_given = false;
};

// A pose file (.jsonl/.json/.csv) or DJI SRT (.srt), by extension; a folder: its photos' own
// metadata (mapping/photo_metadata.hpp).
mapping::TelemetryTrack loadTelemetryFile(const std::filesystem::path& file, const TelemetrySettings& settings);

// path.json "telemetry" fields (beside "source"): format, dialect, time_source, blocks_total,
// blocks_skipped {count, first: [{block, line, reason}]}, altitude_reference {field, reference,
// ground}, angle_sources {heading, pitch, roll: {source: frames}}, frames_interpolated and
// camera_track_enu [[e, n, u], ...] (over `rows`; drawn by `gapf plot` and the HTML viewer).
nlohmann::json telemetryJson(const mapping::TelemetryTrack& track, const std::optional<mapping::HomePoint>& home,
                             const std::vector<TrackRow>& rows);

// Every pose of the track and, between good SRT blocks, the interpolated poses of skipped ones,
// in block / record order (`gapf telemetry`). The track must be resolved.
std::vector<TrackRow> rowsOfTrack(const mapping::TelemetryTrack& track);

// CSV: frame,time_s,lat,lon,alt_m,e_m,n_m,u_m,yaw_deg,pitch_deg,roll_deg,source_block,interpolated
// (alt_m as in the telemetry; lat/lon from W when the telemetry is ENU and W is geodetic, else empty).
std::string trackCsv(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo);
// GeoJSON FeatureCollection: a LineString of the camera positions, then one Point per frame with
// the row's fields as properties; coordinates [lon, lat, U] (U: height above W's ground).
// Needs a geodetic W (throws InputError otherwise).
nlohmann::json trackGeoJson(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo);
// KML 2.2: the same, altitudes relativeToGround (U).
std::string trackKml(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo);

// OUT/track.csv and, when W is geodetic, OUT/track.geojson, atomically.
void writeTrackFiles(const std::filesystem::path& out_dir, const std::vector<TrackRow>& rows,
                     const std::optional<mapping::GeoFrame>& geo);

}  // namespace gapf::pipeline
