// The steps of one `gapf run` sequence after the frame loop (run_steps.hpp); the frame loop,
// detectAndLift, is in run.cpp beside the frame reader.
#include "gapf/pipeline/run_steps.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/common/log.hpp"
#include "gapf/mapping/json_adapter.hpp"
#include "gapf/mapping/photo_metadata.hpp"
#include "gapf/mapping/terrain_obstacles.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "path_document.hpp"

#include <algorithm>
#include <cmath>

namespace gapf::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Vec3 resolveEndpoint(const Endpoint& e, const std::optional<mapping::GeoFrame>& geo, const char* what) {
  if (e.enu) return *e.enu;
  if (e.wgs84) {
    if (!geo) throw InputError(std::string(what) + " is given in WGS84 but the telemetry has no geodetic positions and no --home was given");
    return geo->toEnu(*e.wgs84);
  }
  throw InputError(std::string("no ") + what + " point: give --" + what + " E,N,U, --" + what + "-geo LAT,LON,ALT or a --mission file");
}

json cameraJson(const CameraIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"distortion", k.distortion}};
}

json endpointJson(const Vec3& p_W, const std::optional<mapping::GeoFrame>& geo) {
  json j = {{"enu", planning::toJson(p_W)}};
  if (geo) {
    const mapping::Geodetic g = geo->toGeodetic(p_W);
    j["wgs84"] = {{"lat", g.lat_deg}, {"lon", g.lon_deg}, {"alt", g.alt_m}, {"alt_ref", "home"}};
  }
  return j;
}

// --dem over the flight: the cameras' ground positions grown by the lifting range (foot rays
// further out are rejected by the lifter) and the endpoints; each camera, the start and the goal
// must lie over its data (else exit 2 naming the DEM, before any frame is decoded).
void loadTerrain(const SequenceInput& in, const RunConfig& cfg, SequencePoses& s) {
  if (cfg.dem.empty()) {
    s.terrain = std::make_shared<mapping::FlatTerrain>(cfg.lift.ground_z);
    return;
  }
  const std::string file = cfg.dem.string();
  if (!s.geo)
    throw InputError("sequence '" + in.name + "': --dem needs the flight's geodetic position: the telemetry has no latitude/longitude; give --home LAT,LON",
                     InputError::Where{file, 0, ""});
  Eigen::AlignedBox2d region;
  std::vector<std::pair<Vec3, std::string>> must;
  for (const auto& p : s.track.poses())
    if (p.p_W) {
      region.extend(p.p_W->head<2>());
      must.emplace_back(*p.p_W, "the camera of " + (p.frame.empty() ? "pose " + std::to_string(p.index) : p.frame));
    }
  for (const auto& [e, name] : {std::pair{&cfg.start, "start"}, {&cfg.goal, "goal"}})
    if (e->enu || e->wgs84) {
      const Vec3 p = resolveEndpoint(*e, s.geo, name);
      region.extend(p.head<2>());
      must.emplace_back(p, std::string("the ") + name);
    }
  if (region.isEmpty()) region.extend(Eigen::Vector2d::Zero());
  const double grow = cfg.lift.max_range_m + cfg.bounds_margin_m;
  region.min().array() -= grow;
  region.max().array() += grow;
  auto dem = std::make_shared<mapping::DemTerrain>(cfg.dem, *s.geo, region);
  for (const auto& [p, what] : must) {
    mapping::requireTerrainCovers(*dem, file, p, what);
    const double ground = *dem->heightAt(p.x(), p.y());
    if (what.rfind("the camera", 0) == 0 && !(p.z() > ground))
      throw InputError("sequence '" + in.name + "': " + what + " (u = " + std::to_string(p.z()) + " m) is not above the DEM's ground there (u = " +
                           std::to_string(ground) + " m)", InputError::Where{file, 0, ""});
  }
  s.terrain = std::move(dem);
}

json terrainJson(const mapping::Terrain* t) {
  if (!t || t->isFlat()) {
    const double z = t ? t->minHeight() : 0.0;
    return {{"model", "flat"}, {"ground_z_m", z},
            {"assumed", "the ground was taken as flat at the take-off height (no --dem given)"}};
  }
  const mapping::TerrainInfo i = t->info();
  return {{"model", i.model}, {"file", i.file}, {"crs", i.crs}, {"size_px", {i.width_px, i.height_px}},
          {"pixel_size", {i.pixel_size_x, i.pixel_size_y}}, {"origin_height_m", i.origin_height_m},
          {"z_range_m", {i.min_z_m, i.max_z_m}}, {"sampling", "bilinear; heights relative to the DEM under W's origin (the take-off point)"}};
}

}  // namespace

void removeStaleTemporaries(const fs::path& out_dir) {
  if (!fs::is_directory(out_dir)) return;
  for (const auto& e : fs::directory_iterator(out_dir)) {
    const std::string f = e.path().filename().string();
    if (!f.empty() && f[0] == '.' && f.find(".tmp.") != std::string::npos) fs::remove(e.path());
  }
}

SequencePoses loadSequencePoses(const SequenceInput& in, const RunConfig& cfg) {
  SequencePoses s;
  if (cfg.fixed_pose) {
    s.track = mapping::TelemetryTrack::fixed(*cfg.fixed_pose);
    if (cfg.home) s.geo = mapping::GeoFrame(cfg.home->lat_deg, cfg.home->lon_deg, cfg.home->ground_abs_alt_m);
    loadTerrain(in, cfg, s);
    return s;
  }
  s.source = !cfg.telemetry.empty() ? cfg.telemetry : in.telemetry;
  // An .srt that no video claims, beside photos that carry their own GPS (a DJI card whose video
  // was deleted): DJI writes SRTs for videos only, so the photos' own metadata is theirs.
  if (cfg.telemetry.empty() && in.telemetry_is_orphan_srt && mapping::folderHasPhotoGps(in.frames_dir)) {
    log::warn("sequence '{}': {} is left aside: the photos carry their own GPS and no video beside them has its name "
              "(give --telemetry {} to use it)", in.name, in.telemetry.filename().string(), in.telemetry.string());
    s.source = in.frames_dir;
  }
  // No pose file or SRT: photos carrying their own GPS and attitude are their own telemetry.
  if (s.source.empty() && !in.frames_dir.empty() && mapping::folderHasPhotoGps(in.frames_dir)) s.source = in.frames_dir;
  if (s.source.empty())
    throw InputError("sequence '" + in.name + "': no telemetry found (poses.jsonl, poses.csv or an .srt beside the frames, "
                     "or photos with GPS metadata); give --telemetry FILE or a fixed pose with --pose ALT,PITCH,HEADING");
  if (!fs::is_regular_file(s.source) && !fs::is_directory(s.source)) throw InputError(s.source.string() + ": no such telemetry file");
  TelemetrySettings settings{cfg.altitude_m, cfg.attitude, cfg.srt};
  settings.ground_altitude_given = cfg.home && cfg.home->ground_abs_alt_m;
  s.track = loadTelemetryFile(s.source, settings);
  s.geo = mapping::geoFrameFor(s.track, cfg.home);
  s.track.resolve(s.geo, cfg.resolve);
  loadTerrain(in, cfg, s);
  return s;
}

SequenceMap buildSequenceMap(const SequenceInput& in, const RunConfig& cfg, const SequencePoses& poses,
                             const FrameStage& frames) {
  SequenceMap m;
  m.fused = frames.mapper->obstacles();
  m.obstacles = mapping::planningObstacles(m.fused);
  m.start = resolveEndpoint(cfg.start, poses.geo, "start");
  m.goal = resolveEndpoint(cfg.goal, poses.geo, "goal");
  std::vector<Vec3> points = frames.camera_positions;
  // Planning volume (README.md): cameras widen it horizontally only. Their altitude does not raise
  // the ceiling, max(obstacle tops, start, goal) + bounds_margin_m; the floor is the ground (over a
  // DEM its lowest point under the volume).
  for (Vec3& p : points) p.z() = cfg.lift.ground_z;
  points.push_back(m.start);
  points.push_back(m.goal);
  // Planning keeps safety radius + k sigma from each estimate and its top's upper bound (mapping
  // README "Uncertainty"); start and goal stay free (inflation reduced there, flagged).
  m.inflated = mapping::inflateForPlanning(m.fused, cfg.inflation, {m.start, m.goal}, cfg.safety_radius + cfg.map_margin_m);
  for (std::size_t i = 0; i < m.fused.size(); ++i)
    if (m.inflated.inflation[i].reduced)
      log::warn("sequence '{}': obstacle {} is inflated by k = {:.2f} instead of {} sigma: the start or goal lies near it",
                in.name, m.fused[i].obstacle.id, m.inflated.inflation[i].k, cfg.inflation.k_sigma);
  m.bounds = mapping::mapBounds(m.inflated.obstacles, points, cfg.bounds_margin_m, cfg.lift.ground_z);
  if (poses.terrain && !poses.terrain->isFlat()) {
    const double floor = mapping::lowestGroundUnder(*poses.terrain, m.bounds.min.head<2>(), m.bounds.max.head<2>(), 41)
                             .value_or(poses.terrain->minHeight());
    m.bounds.min.z() = std::min(floor, m.bounds.max.z() - cfg.bounds_margin_m);
    m.ground = mapping::terrainObstacles(*poses.terrain, m.bounds);
  }
  m.obstacle_list = mapping::fusedObstaclesJson(m.fused, poses.geo, &m.inflated.inflation);
  return m;
}

void writeMapFiles(const SequenceInput& in, const RunConfig& cfg, const SequenceMap& map, const fs::path& out_dir) {
  mapping::writeObstacleMap(map.obstacles, map.bounds, out_dir / "map.bt", cfg.map_resolution_m, cfg.threat);
  writeFileAtomically(out_dir / "obstacles.json",
                      json{{"format", "gapf.obstacles"}, {"version", 1}, {"sequence", in.name}, {"obstacles", map.obstacle_list}}.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

double planningMargin(const world::PrimitiveWorld& world, const Vec3& start, const Vec3& goal, double safety_radius,
                      double map_margin_m, const std::string& sequence) {
  if (map_margin_m > 0.0 && !(world.isFree(start, safety_radius + map_margin_m) && world.isFree(goal, safety_radius + map_margin_m))) {
    log::warn("sequence '{}': the start or goal lies within the map margin ({} m) of a mapped obstacle: "
              "planning with the safety radius alone", sequence, map_margin_m);
    return 0.0;
  }
  return map_margin_m;
}

SequencePlan planSequence(const RunConfig& cfg, const SequenceMap& map, const std::string& sequence) {
  std::vector<gapf::Obstacle> obstacles = map.inflated.obstacles;
  obstacles.insert(obstacles.end(), map.ground.begin(), map.ground.end());
  const world::PrimitiveWorld world(map.bounds, std::move(obstacles), cfg.threat);
  auto planner = planning::makePlanner(cfg.planner, cfg.planners);
  SequencePlan plan;
  plan.planner = planner->name();
  plan.margin_m = planningMargin(world, map.start, map.goal, cfg.safety_radius, cfg.map_margin_m, sequence);
  const planning::PlanningProblem problem{&world, &world, map.start, map.goal, cfg.safety_radius + plan.margin_m, cfg.seed};
  plan.result = planner->solve(problem, cfg.stop.make().withCancelFlag(interruptFlag()));
  return plan;
}

json sequenceDocument(const SequenceInput& in, const detect::ModelInfo& model, const RunConfig& cfg, const SequencePoses& poses,
                      const FrameStage& frames, const SequenceMap& map, const SequencePlan& plan, SequenceReport& report) {
  const auto& geo = poses.geo;
  const auto& inflated = map.inflated;
  const auto& result = plan.result;
  const Vec3& start = map.start;
  const Vec3& goal = map.goal;
  report.status = std::string(planning::toString(result.status));
  json doc = pathDocument({plan.planner, &cfg.planners, cfg.seed, cfg.safety_radius, endpointJson(start, geo),
                           endpointJson(goal, geo), (goal - start).norm(), &result, false, cfg.timings});
  doc.update(json{{"sequence",
               {{"name", in.name},
                {"input", (in.video.empty() ? in.frames_dir : in.video).string()},
                {"frames_total", report.frames_total},
                {"frames_used", report.frames_used},
                {"frames_skipped", report.frames_skipped},
                {"skipped", frames.skipped},
                {"frame_step", cfg.frame_step},
                {"keyframes", frames.keyframes}}},
              {"model",
               {{"file", model.path.string()},
                {"input_size", {model.input_size.width, model.input_size.height}},
                {"classes", model.class_names},
                {"class_map", cfg.class_map.empty() ? std::string("by name") : cfg.class_map.string()},
                {"conf_threshold", cfg.detector.conf_threshold},
                {"iou_threshold", cfg.detector.iou_threshold}}},
              {"camera", cameraJson(*frames.camera)},
              {"cameras", [&] {  // every distinct camera of the frames (photos of several cameras)
                 json all = json::array();
                 for (const auto& [k, source] : frames.cameras) {
                   json c = cameraJson(k);
                   c["source"] = source;
                   all.push_back(c);
                 }
                 return all;
               }()},
              {"telemetry", {{"source", poses.source.empty() ? std::string("fixed pose") : poses.source.string()}}},
              {"map_margin_m", plan.margin_m},
              {"uncertainty",
               {{"gps_sigma_m", cfg.fusion.uncertainty.pose.gps_sigma_m},
                {"heading_sigma_deg", cfg.fusion.uncertainty.pose.heading_sigma_deg},
                {"altitude_sigma_m", cfg.fusion.uncertainty.pose.altitude_sigma_m},
                {"k_sigma", cfg.inflation.k_sigma},
                {"top_upper_bound", cfg.inflation.use_top_bound},
                {"reduced", static_cast<int>(std::count_if(inflated.inflation.begin(), inflated.inflation.end(), [](const auto& f) { return f.reduced; }))}}},
              {"bounds", {{"min", planning::toJson(map.bounds.min)}, {"max", planning::toJson(map.bounds.max)}}},
              {"terrain", terrainJson(poses.terrain.get())}});
  doc["telemetry"].update(telemetryJson(poses.track, cfg.home, frames.track_rows));
  if (geo) {
    doc["home"] = {{"lat", geo->originLat()}, {"lon", geo->originLon()}};
    if (geo->groundAbsoluteAltitude()) doc["home"]["alt"] = *geo->groundAbsoluteAltitude();
  }
  {  // README "Coverage": a path over ground no used frame observed is not a success.
    std::vector<Vec3> path_W;
    for (const auto& w : result.path) path_W.push_back(w.p_W);
    report.status = applyCoverage(doc, frames.coverage, path_W, start, goal, report.frames_used, report.frames_skipped, cfg.coverage,
                                  cfg.allow_unobserved);
    if (report.status != planning::toString(result.status)) log::warn("sequence '{}': {}", in.name, doc["message"].get<std::string>());
  }
  doc["obstacles"] = map.obstacle_list;
  if (poses.terrain && !poses.terrain->isFlat()) {
    // The planner kept the safety radius from the DEM's ground boxes (terrain_obstacles.hpp); the
    // path's least height above the DEM itself, sampled every metre, is recorded as the check of
    // that, and a path below the safety radius is not a success.
    std::optional<double> clearance;
    for (std::size_t i = 0; i + 1 < result.path.size(); ++i) {
      const Vec3 a = result.path[i].p_W, b = result.path[i + 1].p_W;
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm())));
      for (int k = 0; k <= n; ++k) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        if (const auto z = poses.terrain->heightAt(p.x(), p.y())) clearance = clearance ? std::min(*clearance, p.z() - *z) : p.z() - *z;
      }
    }
    if (clearance) {
      doc["terrain"]["path_clearance_min_m"] = *clearance;
      if (*clearance < cfg.safety_radius) {
        const std::string why = "the path comes within " + std::to_string(*clearance) + " m of the DEM's ground (safety radius " +
                                std::to_string(cfg.safety_radius) + " m)";
        log::warn("sequence '{}': {}", in.name, why);
        report.status = failSequence(doc, "ground_too_close", "terrain: " + why);
      }
    }
  }
  if (cfg.timings) {
    const double total = report.detect_s + report.mapping_s + report.planning_s;
    doc["timing"] = {{"detect_s", report.detect_s}, {"mapping_s", report.mapping_s}, {"planning_s", report.planning_s},
                     {"frames_per_second", total > 0 ? report.frames_used / total : 0.0}};
  }
  return doc;
}

void writeSequenceOutputs(const json& doc, const RunConfig& cfg, const FrameStage& frames, const SequencePoses& poses,
                          const fs::path& out_dir) {
  // Exports beside path.json (gapf export's formats), then path.json last: its presence marks
  // the sequence complete.
  if (!cfg.exports.empty()) {
    const PathDocument exported = parsePathDocument(doc, (out_dir / "path.json").string());
    // A path that is not a complete success does not leave as a mission (gapf export's rule).
    if (exported.status != "exact")
      log::warn("sequence '{}': status '{}': its exports are not written (gapf export --allow-partial writes them marked partial)",
                exported.name, exported.status);
    for (const std::string& name : cfg.exports) {
      if (exported.status != "exact") break;
      const auto format = parseExportFormat(name);
      exportPath(exported, *format, ExportConfig{}, out_dir / ("path" + std::string(defaultExtension(*format))));
    }
  }
  writeTrackFiles(out_dir, frames.track_rows, poses.geo);
  writeFileAtomically(out_dir / "path.json", doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace gapf::pipeline
