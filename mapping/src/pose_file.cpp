// Pose files: JSON lines (records parsed in json_adapter.cpp) or CSV with a header line.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "gapf/common/atomic_file.hpp"
#include "pose_record.hpp"
#include "text_util.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace gapf::mapping {

namespace {

using detail::PoseRecord;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw detail::inputErrorAt(where, what);
}

std::vector<std::string> splitCsv(std::string_view line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      cells.emplace_back(detail::trim(cur));
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  cells.emplace_back(detail::trim(cur));
  return cells;
}

std::vector<std::pair<int, PoseRecord>> readCsv(const std::vector<std::string_view>& lines,
                                                 const std::string& source) {
  std::size_t h = 0;
  while (h < lines.size() && detail::trim(lines[h]).empty()) ++h;
  if (h == lines.size()) fail(source, "empty pose file");
  const auto header = splitCsv(lines[h]);
  const std::string hwhere = source + ":" + std::to_string(h + 1);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i].empty()) fail(hwhere, "empty column name in the header (column " + std::to_string(i + 1) + ")");
    if (!col.emplace(header[i], i).second) fail(hwhere, "column \"" + header[i] + "\" given twice");
  }
  auto has = [&](const char* n) { return col.count(n) > 0; };
  if (!has("frame") && !has("index")) fail(hwhere, "header has neither a \"frame\" nor an \"index\" column");
  const bool enu = has("x") || has("y") || has("z");
  const bool geo = has("lat") || has("lon");
  if (enu && !(has("x") && has("y") && has("z"))) fail(hwhere, "header needs all of the columns x, y, z");
  if (geo && !(has("lat") && has("lon") && (has("rel_alt") || has("alt") || has("abs_alt"))))
    fail(hwhere, "header needs the columns lat, lon and rel_alt (or alt / abs_alt)");
  if (has("alt") && has("abs_alt")) fail(hwhere, "give the column \"alt\" or \"abs_alt\", not both");
  if (!enu && !geo) fail(hwhere, "header has no position columns (x, y, z or lat, lon, alt)");

  std::vector<std::pair<int, PoseRecord>> out;
  for (std::size_t i = h + 1; i < lines.size(); ++i) {
    if (detail::trim(lines[i]).empty()) continue;
    const int line_no = static_cast<int>(i + 1);
    const std::string where = source + ":" + std::to_string(line_no);
    const auto cells = splitCsv(lines[i]);
    if (cells.size() != header.size())
      fail(where, "has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()));
    auto cell = [&](const char* n) -> std::optional<std::string> {
      auto it = col.find(n);
      if (it == col.end() || cells[it->second].empty()) return std::nullopt;
      return cells[it->second];
    };
    auto num = [&](const char* n) -> std::optional<double> {
      auto c = cell(n);
      if (!c) return std::nullopt;
      auto v = detail::parseDouble(*c);
      if (!v) fail(where, std::string("\"") + n + "\" is not a finite number: \"" + *c + "\"");
      return v;
    };
    PoseRecord r;
    r.frame = cell("frame");
    if (auto c = cell("index")) {
      auto v = detail::parseInt(*c);
      if (!v || *v < 0) fail(where, "\"index\" must be a non-negative integer, got \"" + *c + "\"");
      r.index = v;
    }
    r.t = num("t");
    if (enu) {
      auto x = num("x"), y = num("y"), z = num("z");
      if (x || y || z) {
        if (!(x && y && z)) fail(where, "x, y, z must all be given");
        r.enu = Vec3(*x, *y, *z);
      }
    }
    r.lat = num("lat");
    r.lon = num("lon");
    r.rel_alt = num("rel_alt");
    r.abs_alt = has("alt") ? num("alt") : num("abs_alt");
    r.heading = num("heading_deg");
    r.pitch = num("pitch_deg");
    r.roll = num("roll_deg");
    out.emplace_back(line_no, std::move(r));
  }
  return out;
}

FramePose toPose(const PoseRecord& r, const std::string& where, const AttitudeDefaults& d) {
  FramePose p;
  if (!r.frame && !r.index) fail(where, "missing \"frame\" (or \"index\")");
  if (r.frame) p.frame = *r.frame;
  if (r.index) p.index = static_cast<int>(*r.index);
  if (r.t) {
    if (*r.t < 0.0) fail(where, "\"t\" must not be negative");
    p.t = *r.t;
  }
  // Beyond these a number is corrupt, not a flight: 10,000 km from home, 1,000 km up or down.
  constexpr double kMaxEnuM = 1e7, kMaxAltM = 1e6;
  if (r.enu && !(r.enu->cwiseAbs().maxCoeff() <= kMaxEnuM))
    fail(where, "\"enu\" out of range (|e|, |n|, |u| <= 1e7 m)");
  for (const auto& [v, name] : {std::pair{&r.rel_alt, "rel_alt"}, {&r.abs_alt, "alt"}})
    if (*v && !(std::abs(**v) <= kMaxAltM)) fail(where, "\"" + std::string(name) + "\" out of range (|alt| <= 1e6 m)");
  if (r.enu) {
    p.p_W = *r.enu;
  } else if (r.lat || r.lon) {
    if (!r.lat) fail(where, "missing \"lat\"");
    if (!r.lon) fail(where, "missing \"lon\"");
    if (!r.rel_alt && !r.abs_alt) fail(where, "missing \"rel_alt\" (metres above home) or \"alt\" (absolute)");
    if (std::abs(*r.lat) > 90.0) fail(where, "\"lat\" out of range [-90, 90]");
    if (std::abs(*r.lon) > 180.0) fail(where, "\"lon\" out of range [-180, 180]");
    Geodetic g;
    g.lat_deg = *r.lat;
    g.lon_deg = *r.lon;
    if (r.rel_alt) {  // preferred: needs no ground altitude
      g.alt_m = *r.rel_alt;
      g.alt_ref = AltitudeRef::RelativeToHome;
    } else {
      g.alt_m = *r.abs_alt;
      g.alt_ref = AltitudeRef::Absolute;
    }
    p.geodetic = g;
  } else {
    fail(where, "missing position (\"enu\": [x, y, z] or \"lat\", \"lon\", \"alt\")");
  }
  const AngleSource fallback = d.given ? AngleSource::Given : AngleSource::Default;
  p.heading_deg = r.heading.value_or(d.heading_deg);
  p.heading_from_telemetry = r.heading.has_value() || d.given;
  p.heading_source = r.heading ? AngleSource::File : fallback;
  p.pitch_deg = r.pitch.value_or(d.pitch_deg);
  p.pitch_from_telemetry = r.pitch.has_value() || d.given;
  p.pitch_source = r.pitch ? AngleSource::File : fallback;
  p.roll_deg = r.roll.value_or(d.roll_deg);
  p.roll_source = r.roll ? AngleSource::File : fallback;
  if (p.pitch_deg < -90.0 || p.pitch_deg > 90.0) fail(where, "\"pitch_deg\" out of range [-90, 90]");
  return p;
}

}  // namespace

TelemetryTrack parsePoseFile(std::string_view text, std::string_view source_view, bool csv,
                             const AttitudeDefaults& defaults) {
  const std::string source(source_view);
  const auto lines = detail::splitLines(text);
  std::vector<std::pair<int, PoseRecord>> records;
  if (csv) {
    records = readCsv(lines, source);
  } else {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (detail::trim(lines[i]).empty()) continue;
      const int line_no = static_cast<int>(i + 1);
      records.emplace_back(line_no, detail::parsePoseJsonLine(lines[i], source + ":" + std::to_string(line_no)));
    }
  }
  if (records.empty()) fail(source, "no poses in the pose file");

  std::vector<FramePose> poses;
  std::map<std::string, int> frame_line;
  std::map<int, int> index_line;
  const bool has_time = records.front().second.t.has_value();
  for (const auto& [line_no, r] : records) {
    const std::string where = source + ":" + std::to_string(line_no);
    FramePose p = toPose(r, where, defaults);
    p.source_line = line_no;
    if (r.t.has_value() != has_time)
      fail(where, has_time ? "missing \"t\" (earlier lines have it)" : "has \"t\" but earlier lines do not");
    if (!p.frame.empty()) {
      auto [it, fresh] = frame_line.emplace(p.frame, line_no);
      if (!fresh) fail(where, "frame \"" + p.frame + "\" already given on line " + std::to_string(it->second));
    }
    if (p.index >= 0) {
      auto [it, fresh] = index_line.emplace(p.index, line_no);
      if (!fresh) fail(where, "index " + std::to_string(p.index) + " already given on line " + std::to_string(it->second));
    }
    if (!has_time) p.t = static_cast<double>(poses.size());
    if (has_time && !poses.empty() && !(p.t > poses.back().t))
      fail(where, "\"t\" = " + std::to_string(p.t) + " is not after the previous line's");
    poses.push_back(std::move(p));
  }
  TelemetryTrack track(source, std::move(poses), has_time);
  track.info.format = "pose file";
  track.info.dialect = csv ? "CSV" : "JSON lines";
  track.info.time_source = has_time ? "t" : "none";
  track.info.blocks_total = static_cast<int>(records.size());
  const FramePose& first = track.poses().front();
  track.info.altitude_field = first.p_W ? "enu" : first.geodetic->alt_ref == AltitudeRef::Absolute ? "alt" : "rel_alt";
  track.info.altitude_ref = first.geodetic ? first.geodetic->alt_ref : AltitudeRef::RelativeToHome;
  return track;
}

TelemetryTrack loadPoseFile(const std::filesystem::path& path, const AttitudeDefaults& defaults) {
  const std::string text = readFile(path, "pose file");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  bool csv = ext == ".csv";
  if (ext != ".csv" && ext != ".jsonl" && ext != ".json" && ext != ".ndjson") {
    const auto first = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
    csv = first == std::string::npos || text[first] != '{';
  }
  return parsePoseFile(text, path.string(), csv, defaults);
}

}  // namespace gapf::mapping
