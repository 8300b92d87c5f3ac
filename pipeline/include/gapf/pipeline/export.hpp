#pragma once
// Where a path leaves gapf: mission-tool and GIS exports (QGroundControl .plan, QGC WPL 110,
// GeoJSON, KML, CSV), the self-contained HTML 3D viewer, PNG plots and overlay videos.
// Every input is a path document ("gapf.path" v1, planning/README.md); every output is written
// atomically. Formats and choices: pipeline/README-export.md.
#include "gapf/common/input_error.hpp"
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/planning/planner.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gapf::pipeline {

// ---------------------------------------------------------------------------------------------
// The path document, as far as the exporters need it.

// A WGS84 point: lat/lon in degrees, alt in metres (for a home point: its absolute altitude,
// written to QGC's plannedHomePosition and WPL item 0 as given).
struct GeoPoint {
  double lat = 0.0;
  double lon = 0.0;
  double alt = 0.0;
};

struct PathWaypoint {
  Vec3 p_W = Vec3::Zero();
  std::string stage;  // "start", "irrt", "iapf", "sub-goal", "goal", ... (planning::toString(Stage))
};

struct PathObstacle {
  gapf::Obstacle obstacle;
  double threat_distance = 0.0;  // rho_i (Eq. 7) as the planner used it
};

struct PathTreeNode {
  Vec3 p_W = Vec3::Zero();
  int parent = -1;
};

struct PathDocument {
  std::string source;  // file name (or "<memory>") for messages
  std::string name;    // scenario or sequence name ("" if none)
  std::string planner;
  std::string status;
  double safety_radius = planning::kDefaultSafetyRadiusM;
  double length_m = 0.0;
  double min_clearance_m = 0.0;
  std::optional<Vec3> start_W, goal_W;
  std::optional<GeoPoint> home;  // ENU origin, when the document carries one
  std::optional<gapf::Aabb> bounds;  // the planning volume ("bounds"), when the document has one
  std::vector<PathWaypoint> waypoints;
  std::vector<PathWaypoint> global_path;  // optional "global_path" (the IRRT path before IAPF)
  // Optional "raw_path": the planner's waypoints before post-processing (shortcutting keeps each
  // waypoint's stage but drops the sub-goal escapes' points, which only this path still shows).
  std::vector<PathWaypoint> raw_path;
  std::vector<PathObstacle> obstacles;
  bool has_obstacles = false;  // the document had an "obstacles" array (maybe empty)
  std::vector<PathTreeNode> tree;
  nlohmann::json json;  // the whole document (the viewer embeds it)
};

// Throws InputError naming the file and the JSON field for anything malformed.
PathDocument parsePathDocument(const nlohmann::json& j, const std::string& source);
PathDocument loadPathDocument(const std::filesystem::path& file);
// Takes `raw`'s waypoints as `doc`'s raw_path (document and JSON): `raw` is the same scenario
// planned with post-processing off. Throws InputError if they start or end apart.
void attachRawPath(PathDocument& doc, const PathDocument& raw);

// "lat,lon,alt" (degrees, degrees, metres). Throws InputError with the reason.
GeoPoint parseGeoPoint(std::string_view text, std::string_view what = "--home");

// ---------------------------------------------------------------------------------------------
// Geodesy: W (local ENU at the home point) -> WGS84, through mapping::GeoFrame::atEllipsoidalHeight.

struct GeoWaypoint {
  double lat = 0.0, lon = 0.0;
  double alt_rel = 0.0;  // metres above the home point's ellipsoidal height (QGC frame 3)
};

class EnuToWgs84 {
 public:
  explicit EnuToWgs84(const GeoPoint& home);
  GeoWaypoint operator()(const Vec3& p_W) const;
  const GeoPoint& home() const { return home_; }

 private:
  GeoPoint home_;
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// ---------------------------------------------------------------------------------------------
// Waypoint thinning: Ramer-Douglas-Peucker in 3D whose every removal is re-checked against the
// obstacles (world::PrimitiveWorld).

struct ThinningConfig {
  double tolerance = 0.5;  // [m] largest distance of a removed waypoint from its replacing segment
  // A replacing segment must stay free with radius max(safety_radius, c - tolerance), where c is
  // the smallest clearance of the waypoints it replaces: clearance is kept within the tolerance
  // and never below the safety radius.
  bool keep_clearance = true;
};

struct ThinningResult {
  std::vector<std::size_t> kept;  // indices into the input, ascending, first and last always kept
  std::size_t rejected_shortcuts = 0;  // RDP removals refused by the collision re-check
};

// `obstacles` empty: shape-only thinning (there is nothing to re-check against).
ThinningResult thinWaypoints(const std::vector<Vec3>& points_W, const std::vector<PathObstacle>& obstacles,
                             double safety_radius, const ThinningConfig& config = {});

// ---------------------------------------------------------------------------------------------
// Exports.

enum class ExportFormat { Plan, Wpl, GeoJson, Kml, Csv, Html };
std::string_view toString(ExportFormat f);
std::optional<ExportFormat> parseExportFormat(std::string_view name);  // "plan", "wpl", ...
// The usual file extension (".plan", ".waypoints", ".geojson", ".kml", ".csv", ".html").
std::string_view defaultExtension(ExportFormat f);

// MAV_AUTOPILOT values QGroundControl uses for firmwareType.
enum class Firmware { Px4 = 12, ArduPilot = 3 };

struct ExportConfig {
  std::optional<GeoPoint> home;  // overrides the document's "home"
  bool thin = true;
  ThinningConfig thinning;
  Firmware firmware = Firmware::Px4;
  double cruise_speed = 15.0;  // [m/s] QGC's defaults
  double hover_speed = 5.0;    // [m/s]
  // A path whose status is not "exact" (partial, too_few_frames, unobserved, ...) is refused
  // unless this is set; it is then exported marked partial where the format has a field for it.
  bool allow_partial = false;
};

// Throws InputError (exit 2) when the document must not leave gapf as a mission: a status other
// than "exact" without `config.allow_partial` (the message names the status), or a waypoint
// below the ground or outside the document's planning volume (always). buildMission calls it.
void checkExportable(const PathDocument& doc, const ExportConfig& config);

// The mission: the (thinned) waypoints and their WGS84 coordinates.
struct Mission {
  GeoPoint home;
  std::vector<PathWaypoint> waypoints;
  std::vector<GeoWaypoint> geo;
  std::size_t input_waypoints = 0;
  std::size_t rejected_shortcuts = 0;
  std::string status;    // the document's
  bool partial = false;  // status is not "exact" (exported with --allow-partial)
};

// Throws InputError if the document has no home and none is given, or no waypoints.
Mission buildMission(const PathDocument& doc, const ExportConfig& config);

std::string renderQgcPlan(const Mission& mission, const ExportConfig& config);
std::string renderQgcWpl(const Mission& mission);
std::string renderGeoJson(const Mission& mission, const PathDocument& doc);
std::string renderKml(const Mission& mission, const PathDocument& doc);
std::string renderCsv(const Mission& mission);
// The viewer shows the document as planned (no thinning, no home needed).
std::string renderViewerHtml(const PathDocument& doc);

struct ExportSummary {
  std::filesystem::path file;
  ExportFormat format = ExportFormat::Plan;
  std::size_t input_waypoints = 0;
  std::size_t written_waypoints = 0;
  std::size_t rejected_shortcuts = 0;
};

// The library entry point (gapf export, gapf run --export): renders and writes `out` atomically.
ExportSummary exportPath(const PathDocument& doc, ExportFormat format, const ExportConfig& config,
                         const std::filesystem::path& out);

// Several formats at once (gapf run --export plan,kml,...): writes <dir>/<stem><extension> for
// each name in `formats` ("plan", "wpl", "geojson", "kml", "csv", "html"). Every name is checked
// before anything is written; an unknown one throws InputError naming it.
std::vector<ExportSummary> exportFormats(const PathDocument& doc, const std::vector<std::string>& formats,
                                         const ExportConfig& config, const std::filesystem::path& dir,
                                         const std::string& stem = "path");

// ---------------------------------------------------------------------------------------------
// Pictures.

struct PlotConfig {
  int size_px = 1000;          // the longer side of the drawing area
  bool draw_tree = true;
  bool draw_threat_zones = true;
};

struct PlotFiles {
  std::filesystem::path top, side;
};

// Writes <out_dir>/<stem>-top.png (E-N) and <stem>-side.png (along start->goal vs up).
// `stem` empty: the document's name, else "path".
PlotFiles plotPath(const PathDocument& doc, const std::filesystem::path& out_dir, const PlotConfig& config = {},
                   const std::string& stem = "");

// Overlay video of a `gapf detect --annotate` run: the annotated frames listed in its
// summary.json (schema gapf.detect-summary/1), in order, as MJPG .avi. Returns the frame count.
std::size_t writeOverlayVideo(const std::filesystem::path& detect_summary, const std::filesystem::path& out_avi,
                              double fps = 5.0);

}  // namespace gapf::pipeline
