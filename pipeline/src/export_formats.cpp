// Mission-tool and GIS writers: QGroundControl .plan, QGC WPL 110, GeoJSON, KML, CSV.
// Field-by-field choices are documented in pipeline/README-export.md.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/pipeline/export.hpp"
#include "text_format.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace gapf::pipeline {
namespace {

using nlohmann::json;
using text::csvField;
using text::xmlEscape;

constexpr int kMavCmdNavWaypoint = 16;      // MAV_CMD_NAV_WAYPOINT
constexpr int kMavFrameGlobal = 0;          // MAV_FRAME_GLOBAL (absolute altitude): WPL home item
constexpr int kMavFrameGlobalRelAlt = 3;    // MAV_FRAME_GLOBAL_RELATIVE_ALT
constexpr int kMavTypeQuadrotor = 2;        // MAV_TYPE_QUADROTOR (QGC's "multi-rotor")
constexpr int kQgcAltitudeModeRelative = 1; // QGroundControl: altitude relative to launch

std::string num(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.0000"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// JSON numbers: degrees to 1e-10 (0.01 mm), metres to 1e-6, so that files read "47.397742"
// rather than "47.397741999999994".
double roundTo(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(v * scale) / scale;
  return r == 0.0 ? 0.0 : r;  // no -0
}
double jdeg(double v) { return roundTo(v, 10); }
double jm(double v) { return roundTo(v, 6); }

// Text formats: 1e-9 degree is about 0.1 mm; altitudes to 0.1 mm.
std::string deg(double v) { return num(v, 9); }
std::string metres(double v) { return num(v, 4); }

// Where an obstacle is put on a map: its centre (sphere, box) or the centre of its base (column).
Vec3 obstacleAnchor(const gapf::Obstacle& o) { return o.p_W; }

json obstacleProperties(const PathObstacle& po) {
  const gapf::Obstacle& o = po.obstacle;
  json p = {{"kind", "obstacle"},
            {"id", o.id},
            {"class", std::string(toString(o.cls))},
            {"confidence", o.confidence},
            {"threat_distance", po.threat_distance},
            {"shape", std::string(gapf::toString(o.shape))},
            {"radius", nullptr},
            {"height", nullptr}};
  switch (o.shape) {
    case gapf::Shape::Sphere: p["radius"] = o.radius; p["height"] = 2.0 * o.radius; break;
    case gapf::Shape::Column: p["radius"] = o.radius; p["height"] = o.height; break;
    case gapf::Shape::Box:
      p["height"] = 2.0 * o.half_extents.z();
      p["size_e"] = 2.0 * o.half_extents.x();
      p["size_n"] = 2.0 * o.half_extents.y();
      break;
  }
  return p;
}

// KML colours are aabbggrr.
std::string_view kmlClassColour(ObstacleClass c) {
  switch (c) {
    case ObstacleClass::Tree: return "ff578b2e";
    case ObstacleClass::Pole: return "ffb48246";
    case ObstacleClass::Sign: return "ff008cff";
    case ObstacleClass::Building: return "ff6b7d8b";
  }
  return "ff808080";
}

}  // namespace

std::string_view toString(ExportFormat f) {
  switch (f) {
    case ExportFormat::Plan: return "plan";
    case ExportFormat::Wpl: return "wpl";
    case ExportFormat::GeoJson: return "geojson";
    case ExportFormat::Kml: return "kml";
    case ExportFormat::Csv: return "csv";
    case ExportFormat::Html: return "html";
  }
  return "?";
}

std::optional<ExportFormat> parseExportFormat(std::string_view name) {
  for (ExportFormat f : {ExportFormat::Plan, ExportFormat::Wpl, ExportFormat::GeoJson, ExportFormat::Kml,
                         ExportFormat::Csv, ExportFormat::Html})
    if (name == toString(f)) return f;
  return std::nullopt;
}

std::string_view defaultExtension(ExportFormat f) {
  switch (f) {
    case ExportFormat::Plan: return ".plan";
    case ExportFormat::Wpl: return ".waypoints";
    case ExportFormat::GeoJson: return ".geojson";
    case ExportFormat::Kml: return ".kml";
    case ExportFormat::Csv: return ".csv";
    case ExportFormat::Html: return ".html";
  }
  return "";
}

Mission buildMission(const PathDocument& doc, const ExportConfig& config) {
  if (doc.waypoints.empty()) throw InputError(doc.source + ": waypoints: the path has no waypoints");
  checkExportable(doc, config);
  Mission m;
  m.status = doc.status;
  m.partial = doc.status != "exact";
  if (config.home) {
    m.home = *config.home;
    if (doc.home && (std::abs(doc.home->lat - m.home.lat) > 1e-9 || std::abs(doc.home->lon - m.home.lon) > 1e-9 ||
                     std::abs(doc.home->alt - m.home.alt) > 1e-6))
      log::warn("{}: the given home point overrides the document's home ({:.9f}, {:.9f}, {:.3f})", doc.source,
                doc.home->lat, doc.home->lon, doc.home->alt);
  } else if (doc.home) {
    m.home = *doc.home;
  } else {
    throw InputError(doc.source +
                                ": no home point: the path document has no \"home\" {\"lat\", \"lon\", \"alt\"}; "
                                "give one with --home lat,lon,alt");
  }
  m.input_waypoints = doc.waypoints.size();
  if (config.thin) {
    if (!doc.has_obstacles)
      log::warn("{}: no obstacles in the path document: thinning keeps the shape only, clearance is not re-checked",
                doc.source);
    std::vector<Vec3> points;
    points.reserve(doc.waypoints.size());
    for (const PathWaypoint& w : doc.waypoints) points.push_back(w.p_W);
    const ThinningResult thin = thinWaypoints(points, doc.obstacles, doc.safety_radius, config.thinning);
    for (size_t i : thin.kept) m.waypoints.push_back(doc.waypoints[i]);
    m.rejected_shortcuts = thin.rejected_shortcuts;
  } else {
    m.waypoints = doc.waypoints;
  }
  const EnuToWgs84 toGeo(m.home);
  for (const PathWaypoint& w : m.waypoints) m.geo.push_back(toGeo(w.p_W));
  return m;
}

std::string renderQgcPlan(const Mission& mission, const ExportConfig& config) {
  json items = json::array();
  for (size_t i = 0; i < mission.geo.size(); ++i) {
    const GeoWaypoint& g = mission.geo[i];
    // params: hold time, acceptance radius (0: firmware default), pass radius, yaw (NaN, which
    // QGC writes as null: keep the firmware's heading behaviour), lat, lon, alt.
    items.push_back({{"AMSLAltAboveTerrain", nullptr},
                     {"Altitude", jm(g.alt_rel)},
                     {"AltitudeMode", kQgcAltitudeModeRelative},
                     {"autoContinue", true},
                     {"command", kMavCmdNavWaypoint},
                     {"doJumpId", i + 1},
                     {"frame", kMavFrameGlobalRelAlt},
                     {"params", json::array({0, 0, 0, nullptr, jdeg(g.lat), jdeg(g.lon), jm(g.alt_rel)})},
                     {"type", "SimpleItem"}});
  }
  json plan = {
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "QGroundControl"},
      {"geoFence", {{"circles", json::array()}, {"polygons", json::array()}, {"version", 2}}},
      {"rallyPoints", {{"points", json::array()}, {"version", 2}}},
      {"mission",
       {{"cruiseSpeed", config.cruise_speed},
        {"firmwareType", static_cast<int>(config.firmware)},
        {"globalPlanAltitudeMode", kQgcAltitudeModeRelative},
        {"hoverSpeed", config.hover_speed},
        {"items", items},
        {"plannedHomePosition", json::array({mission.home.lat, mission.home.lon, mission.home.alt})},
        {"vehicleType", kMavTypeQuadrotor},
        {"version", 2}}}};
  // QGroundControl ignores keys it does not know; a reader of the file sees the mark.
  if (mission.partial) plan["gapf"] = {{"partial", true}, {"status", mission.status}};
  return plan.dump(4) + "\n";
}

std::string renderQgcWpl(const Mission& mission) {
  // Fields are tab separated: index, current, frame, command, p1..p4, lat, lon, alt, autocontinue.
  std::string out = "QGC WPL 110\n";
  auto line = [&out](size_t index, int current, int frame, double lat, double lon, double alt) {
    out += std::to_string(index) + '\t' + std::to_string(current) + '\t' + std::to_string(frame) + '\t' +
           std::to_string(kMavCmdNavWaypoint) + "\t0\t0\t0\t0\t" + deg(lat) + '\t' + deg(lon) + '\t' + metres(alt) +
           "\t1\n";
  };
  // Item 0 is the home position (absolute altitude), as ArduPilot and Mission Planner expect.
  line(0, 1, kMavFrameGlobal, mission.home.lat, mission.home.lon, mission.home.alt);
  for (size_t i = 0; i < mission.geo.size(); ++i)
    line(i + 1, 0, kMavFrameGlobalRelAlt, mission.geo[i].lat, mission.geo[i].lon, mission.geo[i].alt_rel);
  return out;
}

std::string renderGeoJson(const Mission& mission, const PathDocument& doc) {
  json coords = json::array();
  for (const GeoWaypoint& g : mission.geo) coords.push_back({jdeg(g.lon), jdeg(g.lat), jm(g.alt_rel)});
  json stages = json::array();
  for (const PathWaypoint& w : mission.waypoints) stages.push_back(w.stage);
  json features = json::array();
  features.push_back({{"type", "Feature"},
                      {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                      {"properties",
                       {{"kind", "path"},
                        {"name", doc.name.empty() ? std::string("path") : doc.name},
                        {"planner", doc.planner},
                        {"status", doc.status},
                        {"partial", mission.partial},
                        {"waypoints", mission.waypoints.size()},
                        {"altitude", "relative to home"},
                        {"stages", stages}}}});
  const EnuToWgs84 toGeo(mission.home);
  for (const PathObstacle& po : doc.obstacles) {
    const GeoWaypoint g = toGeo(obstacleAnchor(po.obstacle));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", {jdeg(g.lon), jdeg(g.lat), jm(g.alt_rel)}}}},
                        {"properties", obstacleProperties(po)}});
  }
  const json fc = {{"type", "FeatureCollection"},
                   {"name", doc.name.empty() ? std::string("gapf path") : doc.name},
                   {"features", features}};
  return fc.dump(1) + "\n";
}

std::string renderKml(const Mission& mission, const PathDocument& doc) {
  const std::string name = xmlEscape(doc.name.empty() ? std::string("gapf path") : doc.name);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  out += "  <name>" + name + "</name>\n";
  out += "  <Style id=\"path\"><LineStyle><color>ff0000ff</color><width>3</width></LineStyle></Style>\n";
  for (ObstacleClass c : kAllObstacleClasses)
    out += "  <Style id=\"" + std::string(toString(c)) + "\"><IconStyle><color>" + std::string(kmlClassColour(c)) +
           "</color></IconStyle></Style>\n";
  const std::string mark = mission.partial ? " (PARTIAL: " + xmlEscape(mission.status) + ")" : "";
  out += "  <Folder>\n    <name>Path</name>\n    <Placemark>\n      <name>" + name + mark + "</name>\n";
  out += "      <description>" + std::string(mission.partial ? "PARTIAL PATH, not a complete mission: " : "") +
         xmlEscape(doc.planner + " " + doc.status) + ", " + std::to_string(mission.waypoints.size()) +
         " waypoints, altitude relative to home</description>\n";
  out += "      <ExtendedData><Data name=\"partial\"><value>" + std::string(mission.partial ? "true" : "false") +
         "</value></Data></ExtendedData>\n";
  out += "      <styleUrl>#path</styleUrl>\n      <LineString>\n        <tessellate>0</tessellate>\n";
  out += "        <altitudeMode>relativeToGround</altitudeMode>\n        <coordinates>\n";
  for (const GeoWaypoint& g : mission.geo) out += "          " + deg(g.lon) + "," + deg(g.lat) + "," + metres(g.alt_rel) + "\n";
  out += "        </coordinates>\n      </LineString>\n    </Placemark>\n  </Folder>\n";
  out += "  <Folder>\n    <name>Obstacles</name>\n";
  const EnuToWgs84 toGeo(mission.home);
  for (const PathObstacle& po : doc.obstacles) {
    const gapf::Obstacle& o = po.obstacle;
    const GeoWaypoint g = toGeo(obstacleAnchor(o));
    const json props = obstacleProperties(po);
    out += "    <Placemark>\n      <name>" + xmlEscape(o.id) + "</name>\n";
    out += "      <description>" + xmlEscape(std::string(toString(o.cls))) + ", confidence " + num(o.confidence, 2) +
           ", threat distance " + num(po.threat_distance, 2) + " m</description>\n";
    out += "      <styleUrl>#" + std::string(toString(o.cls)) + "</styleUrl>\n      <ExtendedData>\n";
    for (const auto& [key, value] : props.items()) {
      if (key == "kind" || key == "id") continue;
      const std::string text = value.is_null() ? "" : value.is_string() ? value.get<std::string>() : value.dump();
      out += "        <Data name=\"" + xmlEscape(key) + "\"><value>" + xmlEscape(text) + "</value></Data>\n";
    }
    out += "      </ExtendedData>\n      <Point>\n        <altitudeMode>relativeToGround</altitudeMode>\n";
    out += "        <coordinates>" + deg(g.lon) + "," + deg(g.lat) + "," + metres(g.alt_rel) + "</coordinates>\n";
    out += "      </Point>\n    </Placemark>\n";
  }
  out += "  </Folder>\n</Document>\n</kml>\n";
  return out;
}

std::string renderCsv(const Mission& mission) {
  std::string out = "index,stage,e,n,u,lat,lon,alt_rel\n";
  for (size_t i = 0; i < mission.waypoints.size(); ++i) {
    const Vec3& p = mission.waypoints[i].p_W;
    const GeoWaypoint& g = mission.geo[i];
    out += std::to_string(i) + ',' + csvField(mission.waypoints[i].stage) + ',' + metres(p.x()) + ',' + metres(p.y()) +
           ',' + metres(p.z()) + ',' + deg(g.lat) + ',' + deg(g.lon) + ',' + metres(g.alt_rel) + '\n';
  }
  return out;
}

ExportSummary exportPath(const PathDocument& doc, ExportFormat format, const ExportConfig& config,
                         const std::filesystem::path& out) {
  ExportSummary s;
  s.file = out;
  s.format = format;
  s.input_waypoints = doc.waypoints.size();
  if (format == ExportFormat::Html) {
    writeFileAtomically(out, renderViewerHtml(doc));
    s.written_waypoints = doc.waypoints.size();
    return s;
  }
  const Mission mission = buildMission(doc, config);
  std::string text;
  switch (format) {
    case ExportFormat::Plan: text = renderQgcPlan(mission, config); break;
    case ExportFormat::Wpl: text = renderQgcWpl(mission); break;
    case ExportFormat::GeoJson: text = renderGeoJson(mission, doc); break;
    case ExportFormat::Kml: text = renderKml(mission, doc); break;
    case ExportFormat::Csv: text = renderCsv(mission); break;
    case ExportFormat::Html: break;
  }
  writeFileAtomically(out, text);
  s.written_waypoints = mission.waypoints.size();
  s.rejected_shortcuts = mission.rejected_shortcuts;
  return s;
}

std::vector<ExportSummary> exportFormats(const PathDocument& doc, const std::vector<std::string>& formats,
                                         const ExportConfig& config, const std::filesystem::path& dir,
                                         const std::string& stem) {
  std::vector<ExportFormat> parsed;
  for (const std::string& name : formats) {
    const auto f = parseExportFormat(name);
    if (!f) throw InputError("export format '" + name + "' is not one of plan, wpl, geojson, kml, csv, html");
    parsed.push_back(*f);
  }
  std::vector<ExportSummary> out;
  for (ExportFormat f : parsed) out.push_back(exportPath(doc, f, config, dir / (stem + std::string(defaultExtension(f)))));
  return out;
}

}  // namespace gapf::pipeline
