// The camera track outputs and the telemetry facts of path.json (see track.hpp).
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/track.hpp"
#include "text_format.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/mapping/photo_metadata.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace gapf::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string num(double v, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

// lat, lon of a row: the telemetry's own, else from W.
std::optional<std::pair<double, double>> latLon(const TrackRow& r, const std::optional<mapping::GeoFrame>& geo) {
  if (r.pose.geodetic) return std::make_pair(r.pose.geodetic->lat_deg, r.pose.geodetic->lon_deg);
  if (geo && r.pose.p_W) {
    const auto g = geo->toGeodetic(*r.pose.p_W);
    return std::make_pair(g.lat_deg, g.lon_deg);
  }
  return std::nullopt;
}

const Vec3& enu(const TrackRow& r) {
  if (!r.pose.p_W) throw std::logic_error("track row " + r.frame + " has no ENU position (telemetry not resolved)");
  return *r.pose.p_W;
}

}  // namespace

mapping::TelemetryTrack loadTelemetryFile(const fs::path& file, const TelemetrySettings& s) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) {
    if (s.attitude) throw InputError("--pose beside a folder of photos: the photos carry their own attitude; give --pose alone for one fixed pose");
    mapping::PhotoTrackConfig photos;
    photos.altitude_m = s.altitude_m;
    photos.ground_altitude_given = s.ground_altitude_given;
    return mapping::loadPhotoFolder(file, photos);
  }
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": no such telemetry file");
  if (text::isVideoName(file.filename().string()))
    throw InputError(file.string() + ": a video, not a telemetry file: DJI drones write the telemetry beside it as " +
                     file.stem().string() + ".SRT; give that file");
  if (text::lower(file.extension().string()) == ".srt") {
    mapping::SrtConfig cfg = s.srt;
    if (s.altitude_m) cfg.altitude_m = s.altitude_m;
    if (s.attitude) cfg.defaults = *s.attitude;
    return mapping::loadSrt(file, cfg);
  }
  if (s.altitude_m) throw InputError("--altitude applies to DJI SRT telemetry; " + file.string() + " is a pose file");
  return mapping::loadPoseFile(file, s.attitude.value_or(s.srt.defaults));
}

json telemetryJson(const mapping::TelemetryTrack& track, const std::optional<mapping::HomePoint>& home,
                   const std::vector<TrackRow>& rows) {
  const auto& info = track.info;
  json j;
  if (track.isFixed()) {
    j["format"] = "fixed pose";
  } else {
    j["format"] = info.format;
    j["dialect"] = info.dialect;
    j["time_source"] = info.time_source;
    j["blocks_total"] = info.blocks_total;
    json first = json::array();
    for (std::size_t k = 0; k < info.skipped.size() && k < 10; ++k)
      first.push_back({{"block", info.skipped[k].number}, {"line", info.skipped[k].line}, {"reason", info.skipped[k].reason}});
    j["blocks_skipped"] = {{"count", info.skipped.size()}, {"first", first}};
  }
  const bool absolute = info.altitude_ref == mapping::AltitudeRef::Absolute;
  j["altitude_reference"] = {{"field", track.isFixed() ? std::string("--pose") : info.altitude_field},
                             {"reference", absolute ? "above sea level" : "above take-off / home"},
                             {"ground", mapping::groundReference(track, home)}};
  if (home && home->ground_abs_alt_m && absolute) j["altitude_reference"]["ground_abs_alt_m"] = *home->ground_abs_alt_m;
  std::map<std::string, int> heading, pitch, roll;
  int interpolated = 0;
  for (const auto& r : rows) {
    ++heading[mapping::toString(r.pose.heading_source)];
    ++pitch[mapping::toString(r.pose.pitch_source)];
    ++roll[mapping::toString(r.pose.roll_source)];
    interpolated += r.pose.interpolated ? 1 : 0;
  }
  j["angle_sources"] = {{"heading", heading}, {"pitch", pitch}, {"roll", roll}};
  json cams = json::array();  // the camera track for `gapf plot` and the viewer (mm)
  for (const auto& r : rows)
    if (r.pose.p_W)
      cams.push_back({std::round(r.pose.p_W->x() * 1000.0) / 1000.0, std::round(r.pose.p_W->y() * 1000.0) / 1000.0,
                      std::round(r.pose.p_W->z() * 1000.0) / 1000.0});
  j["camera_track_enu"] = cams;
  j["frames_interpolated"] = interpolated;
  if (!info.photos.empty() || !info.files_skipped.empty()) {  // photo metadata: each photo's sources
    std::set<std::string> used;
    for (const auto& r : rows) used.insert(r.pose.frame);
    json photos = json::array();
    for (const auto& p : info.photos) {
      if (!rows.empty() && !used.count(p.file)) continue;
      json e = {{"file", p.file}, {"model", p.model},     {"time", p.time},     {"position", p.position},
                {"altitude", p.altitude}, {"attitude", p.attitude}, {"camera", p.camera}};
      if (p.takeoff_ground_abs_m) e["takeoff_ground_abs_m"] = *p.takeoff_ground_abs_m;
      photos.push_back(e);
    }
    j["photos"] = photos;
    json skipped = json::array();
    for (const auto& [file, reason] : info.files_skipped) skipped.push_back({{"file", file}, {"reason", reason}});
    j["photos_skipped"] = skipped;
  }
  return j;
}

std::vector<TrackRow> rowsOfTrack(const mapping::TelemetryTrack& track) {
  std::vector<TrackRow> rows;
  if (track.info.skipped.empty()) {  // pose files (by frame name) and complete SRT files: as read
    for (const auto& p : track.poses())
      rows.push_back({static_cast<int>(rows.size()), !p.frame.empty() ? p.frame : std::to_string(p.index), p});
    return rows;
  }
  std::set<int> numbers;
  for (const auto& p : track.poses()) numbers.insert(p.index);
  for (const auto& s : track.info.skipped) numbers.insert(s.number);
  int i = 0;
  for (int n : numbers) {
    auto p = track.findIndex(n);
    if (!p) continue;  // a skipped block before the first or after the last good one
    rows.push_back({i++, p->frame.empty() ? std::to_string(n) : p->frame, *p});
  }
  return rows;
}

std::string trackCsv(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo) {
  std::string out = "frame,time_s,lat,lon,alt_m,e_m,n_m,u_m,yaw_deg,pitch_deg,roll_deg,source_block,interpolated\n";
  for (const auto& r : rows) {
    const Vec3& p = enu(r);
    const auto ll = latLon(r, geo);
    out += text::csvField(r.frame) + "," + num(r.pose.t, 3) + "," + (ll ? num(ll->first, 8) : "") + "," + (ll ? num(ll->second, 8) : "") +
           "," + (r.pose.geodetic ? num(r.pose.geodetic->alt_m, 3) : "") + "," + num(p.x(), 3) + "," + num(p.y(), 3) + "," +
           num(p.z(), 3) + "," + num(r.pose.heading_deg, 2) + "," + num(r.pose.pitch_deg, 2) + "," + num(r.pose.roll_deg, 2) + "," +
           (r.pose.index >= 0 ? std::to_string(r.pose.index) : "") + "," + (r.pose.interpolated ? "yes" : "no") + "\n";
  }
  return out;
}

json trackGeoJson(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo) {
  json line = json::array();
  json features = json::array();
  for (const auto& r : rows) {
    const auto ll = latLon(r, geo);
    if (!ll) throw InputError("the track has no geodetic positions (ENU telemetry and no --home): no GeoJSON");
    const json c = {ll->second, ll->first, enu(r).z()};
    line.push_back(c);
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", c}}},
                        {"properties",
                         {{"frame", r.frame},
                          {"time_s", r.pose.t},
                          {"enu", {enu(r).x(), enu(r).y(), enu(r).z()}},
                          {"yaw_deg", r.pose.heading_deg},
                          {"pitch_deg", r.pose.pitch_deg},
                          {"roll_deg", r.pose.roll_deg},
                          {"source_block", r.pose.index},
                          {"interpolated", r.pose.interpolated}}}});
  }
  json head = {{"type", "Feature"},
               {"geometry", {{"type", "LineString"}, {"coordinates", line}}},
               {"properties", {{"name", "camera track"}, {"frames", rows.size()}, {"altitude", "height above the home ground [m]"}}}};
  features.insert(features.begin(), head);
  return {{"type", "FeatureCollection"}, {"features", features}};
}

std::string trackKml(const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo) {
  std::string coords, points;
  for (const auto& r : rows) {
    const auto ll = latLon(r, geo);
    if (!ll) throw InputError("the track has no geodetic positions (ENU telemetry and no --home): no KML");
    const std::string c = num(ll->second, 8) + "," + num(ll->first, 8) + "," + num(enu(r).z(), 3);
    coords += c + " ";
    points += "    <Placemark><name>" + text::xmlEscape(r.frame) + "</name><description>t " + num(r.pose.t, 3) + " s, yaw " +
              num(r.pose.heading_deg, 1) + ", pitch " + num(r.pose.pitch_deg, 1) + (r.pose.interpolated ? ", interpolated" : "") +
              "</description><Point><altitudeMode>relativeToGround</altitudeMode><coordinates>" + c +
              "</coordinates></Point></Placemark>\n";
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n  <Document>\n"
         "    <name>camera track</name>\n    <Placemark><name>camera track</name><LineString><altitudeMode>relativeToGround"
         "</altitudeMode><coordinates>" + coords + "</coordinates></LineString></Placemark>\n" + points +
         "  </Document>\n</kml>\n";
}

void writeTrackFiles(const fs::path& out_dir, const std::vector<TrackRow>& rows, const std::optional<mapping::GeoFrame>& geo) {
  writeFileAtomically(out_dir / "track.csv", trackCsv(rows, geo));
  if (geo) writeFileAtomically(out_dir / "track.geojson", trackGeoJson(rows, geo).dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace gapf::pipeline
