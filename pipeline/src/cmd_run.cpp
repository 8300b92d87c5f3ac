// gapf run: frames + telemetry -> obstacle map -> G-APF path, per sequence, batch-ready.
#include "gapf/common/input_error.hpp"
#include "gapf/common/quote.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/mission.hpp"
#include "gapf/pipeline/run.hpp"
#include "cli_checks.hpp"
#include "cli_params.hpp"
#include "common_flags.hpp"
#include "gapf/mapping/params.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "speed_options.hpp"
#include "gapf/pipeline/resources.hpp"
#include "gapf/planning/planners.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gapf::pipeline {
namespace {

// --start/--goal (E,N,U) and --start-geo/--goal-geo (LAT,LON,ALT): mapping's parsers.
Endpoint parseEnu(const std::string& text, const std::string& option) { return {mapping::parseEnu(text, option), std::nullopt}; }
Endpoint parseGeo(const std::string& text, const std::string& option) { return {std::nullopt, mapping::parseGeodetic(text, option)}; }

// Range checks shared by the options and the mission file (`what` names the option or field).
void checkLatLon(double lat, double lon, const std::string& what) {
  if (!(std::abs(lat) <= 90.0)) throw InputError(what + ": latitude " + std::to_string(lat) + " is outside [-90, 90]");
  if (!(std::abs(lon) <= 180.0)) throw InputError(what + ": longitude " + std::to_string(lon) + " is outside [-180, 180]");
}
void checkMetres(double v, const std::string& what) {
  if (!(std::abs(v) <= kMaxMetres)) throw InputError(what + ": " + std::to_string(v) + " m is out of range (|value| <= 1e6)");
}
// A file option must name a file: a folder gets a message that says so.
void checkFileOption(const std::string& path, const std::string& option) {
  if (!path.empty() && std::filesystem::is_directory(path))
    throw InputError(option + ": " + path + " is a directory, expected a file");
}

// Mission file: {"start": {"enu": [e, n, u]} | {"wgs84": {"lat", "lon", "alt"}}, "goal": ...,
// "home": {"lat", "lon", "alt"}} (start/goal alt relative to home; home optional, --home wins).
void loadMission(const std::string& file, Endpoint& start, Endpoint& goal, std::optional<mapping::HomePoint>& home) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not valid JSON: " + e.what());
  }
  // Every key known: a typo ("geo" for "wgs84") is an error, not a silently ignored field.
  auto onlyKeys = [&](const nlohmann::json& o, std::initializer_list<const char*> known, const std::string& where) {
    if (!o.is_object()) throw InputError(file + ": " + (where.empty() ? std::string("(top level)") : where) + " must be an object");
    for (const auto& [key, value] : o.items()) {
      bool ok = false;
      std::string list;
      for (const char* k : known) {
        ok = ok || key == k;
        list += (list.empty() ? "" : ", ") + std::string(k);
      }
      if (!ok)
        throw InputError(file + ": " + (where.empty() ? "" : where + ".") + "\"" + quoteUserBytes(key, 60) +
                         "\": unknown key (expected " + list + ")");
    }
  };
  onlyKeys(j, {"description", "name", "start", "goal", "home"}, "");
  for (const char* key : {"start", "goal"})
    if (j.contains(key)) {
      onlyKeys(j[key], {"enu", "wgs84"}, key);
      if (j[key].contains("wgs84")) onlyKeys(j[key]["wgs84"], {"lat", "lon", "alt"}, std::string(key) + ".wgs84");
    }
  if (j.contains("home")) onlyKeys(j["home"], {"lat", "lon", "alt"}, "home");
  auto endpoint = [&](const char* key) {
    if (!j.contains(key)) throw InputError(file + ": " + key + " is missing");
    const auto& e = j[key];
    try {
      if (e.contains("enu")) {
        const auto v = e["enu"].get<std::vector<double>>();
        if (v.size() != 3) throw std::invalid_argument("");
        for (double c : v) checkMetres(c, file + ": " + key + ".enu");
        return Endpoint{Vec3(v[0], v[1], v[2]), std::nullopt};
      }
      if (e.contains("wgs84")) {
        const auto& g = e["wgs84"];
        checkLatLon(g.at("lat").get<double>(), g.at("lon").get<double>(), file + ": " + key + ".wgs84");
        checkMetres(g.at("alt").get<double>(), file + ": " + key + ".wgs84.alt");
        return Endpoint{std::nullopt, mapping::Geodetic{g.at("lat").get<double>(), g.at("lon").get<double>(), g.at("alt").get<double>(),
                                                        mapping::AltitudeRef::RelativeToHome}};
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::exception&) {
    }
    throw InputError(file + ": " + key + " must be {\"enu\": [e, n, u]} or {\"wgs84\": {\"lat\": .., \"lon\": .., \"alt\": ..}}");
  };
  start = endpoint("start");
  goal = endpoint("goal");
  if (j.contains("home")) {
    const auto& h = j["home"];
    try {
      home = mapping::HomePoint{h.at("lat").get<double>(), h.at("lon").get<double>(),
                                h.contains("alt") ? std::optional<double>(h["alt"].get<double>()) : std::nullopt};
    } catch (const std::exception&) {
      home.reset();
    }
    if (!home)
      throw InputError(file + ": home must be {\"lat\": .., \"lon\": .., \"alt\": ..} (alt optional: the ground's absolute altitude)");
    checkLatLon(home->lat_deg, home->lon_deg, file + ": home");
    if (home->ground_abs_alt_m) checkMetres(*home->ground_abs_alt_m, file + ": home.alt");
  }
}

struct RunOptions {
  std::string exports;
  std::string input, model, out = "out", class_map, telemetry, camera, mission, start, goal, start_geo, goal_geo, pose, home, shard;
  std::string keyframes;
  // The options generated from the declarations (run_params.cpp, mapping/src/params.cpp):
  // applied onto the configuration after --config, so that a given option wins over the file.
  DeclaredOptions run_settings;   // RunConfig: --hfov, --planner, --seed, --time-limit, --safety-radius, ...
  DeclaredOptions pose_noise;     // mapping::PoseNoise: --gps-sigma, --heading-sigma
  DeclaredOptions srt;            // mapping::SrtConfig: --altitude (as gapf telemetry's)
  DeclaredOptions detector;       // detect::DetectorConfig: --conf, --rect (as gapf detect's)
  bool quiet = false, force = false, timings = true;
  bool allow_unobserved = false;
  std::string config;                                // --config: mapping's and the detector's settings
  std::string dem;                                   // --dem: the ground's heights (GDAL raster)
  std::string tiles = "off";                         // detector speed options (speed_options.hpp)
  int threads = 0;
};

// --config F: mapping's settings (mapping/include/gapf/mapping/config.hpp, read by its JSON
// adapter; the detector's go to cfg.detector). The command line's options, where given, win over it.
void applyMappingConfig(const mapping::MappingConfig& m, RunConfig& cfg) {
  cfg.lift = m.lift;
  cfg.fusion = m.fusion;
  cfg.threat = m.fusion.threat;  // rho0, tau_floor of Eq. 7: the map's and the planner's
  cfg.srt = m.srt;
  cfg.resolve = m.resolve;
  cfg.map_resolution_m = m.octomap_resolution_m;
}

int runCommand(const RunOptions& o) {
  applyQuiet(o.quiet);  // no progress, no summary and no info logs (warnings and errors stay)
  RunConfig cfg;
  checkFileOption(o.config, "--config");
  if (!o.config.empty()) {
    const ConfigFile file = loadConfigFile(o.config);
    applyMappingConfig(file.mapping, cfg);
    cfg.detector = file.detector;
  }
  cfg.model = resolveModel(o.model);  // no --model: the bundled one (gapf/pipeline/resources.hpp)
  cfg.class_map = o.class_map;
  cfg.telemetry = o.telemetry;
  cfg.camera = o.camera;
  for (const auto& [path, option] : {std::pair{o.telemetry, "--telemetry"}, {o.camera, "--camera"}, {o.mission, "--mission"},
                                     {o.class_map, "--class-map"}, {o.model, "--model"}})
    checkFileOption(path, option);
  o.detector.apply(cfg.detector);
  applyDetectorSpeedOptions(cfg.detector, o.tiles, o.threads);
  o.run_settings.apply(cfg);
  o.pose_noise.apply(cfg.fusion.uncertainty.pose);
  mapping::SrtConfig given_srt;
  o.srt.apply(given_srt);
  if (given_srt.altitude_m) cfg.altitude_m = given_srt.altitude_m;
  if (!o.keyframes.empty()) {
    if (cfg.frame_step > 1) throw InputError("give either --keyframes or --frame-step (= --keyframes step:K), not both");
    cfg.keyframes = parseKeyframes(o.keyframes);
  }
  cfg.timings = o.timings;
  cfg.allow_unobserved = o.allow_unobserved;
  if (!o.exports.empty()) {
    std::stringstream ss(o.exports);
    std::string name;
    while (std::getline(ss, name, ',')) {
      if (!parseExportFormat(name)) throw InputError("--export: '" + name + "' is not one of plan, wpl, geojson, kml, csv, html");
      cfg.exports.push_back(name);
    }
  }
  if (!o.pose.empty()) {
    const mapping::FixedPose p = mapping::parseFixedPose(o.pose, "--pose");
    if (o.telemetry.empty()) {
      cfg.fixed_pose = p;
    } else {  // beside telemetry, --pose gives the angles the file lacks (its ALT is unused)
      cfg.attitude = mapping::AttitudeDefaults{p.heading_deg, p.pitch_deg, p.roll_deg, true};
    }
  }
  if (cfg.altitude_m && cfg.fixed_pose) throw InputError("--altitude applies to telemetry files; --pose already gives the altitude");
  if (!o.home.empty()) {
    cfg.home = mapping::parseHomePoint(o.home, "--home");
  }
  cfg.dem = o.dem;
  if (!o.mission.empty()) {
    for (const auto& [given, option] : {std::pair{o.start, "--start"}, {o.goal, "--goal"}, {o.start_geo, "--start-geo"}, {o.goal_geo, "--goal-geo"}})
      if (!given.empty()) throw InputError(std::string(option) + " and --mission both give the endpoints: give one of them");
    std::optional<mapping::HomePoint> mission_home;
    loadMission(o.mission, cfg.start, cfg.goal, mission_home);
    if (!cfg.home) cfg.home = mission_home;
  }
  if (!o.start.empty()) cfg.start = parseEnu(o.start, "--start");
  if (!o.goal.empty()) cfg.goal = parseEnu(o.goal, "--goal");
  if (!o.start_geo.empty()) cfg.start = parseGeo(o.start_geo, "--start-geo");
  if (!o.goal_geo.empty()) cfg.goal = parseGeo(o.goal_geo, "--goal-geo");
  if (!cfg.start.enu && !cfg.start.wgs84) throw InputError("no start point: give --start E,N,U, --start-geo LAT,LON,ALT or --mission FILE");
  if (!cfg.goal.enu && !cfg.goal.wgs84) throw InputError("no goal point: give --goal E,N,U, --goal-geo LAT,LON,ALT or --mission FILE");

  BatchOptions batch;
  batch.quiet = o.quiet;
  batch.force = o.force;
  if (!o.shard.empty()) {
    int k = 0, n = 0;
    char slash = 0;
    std::stringstream ss(o.shard);
    if (!(ss >> k >> slash >> n) || slash != '/' || !ss.eof() || n < 1 || k < 1 || k > n)
      throw InputError("--shard must be k/n with 1 <= k <= n, got '" + o.shard + "'");
    batch.shard_index = k - 1;
    batch.shard_count = n;
  }

  int failures = 0;
  // Interrupted (SIGINT/SIGTERM, runBatch logged where it stopped) and every error go to main().
  const std::vector<SequenceReport> reports = runBatch(o.input, o.out, cfg, batch, failures);
  if (!o.quiet) {
    double detect_s = 0, mapping_s = 0, planning_s = 0;
    int frames = 0;
    for (const auto& r : reports) {
      detect_s += r.detect_s;
      mapping_s += r.mapping_s;
      planning_s += r.planning_s;
      frames += r.frames_used;
      if (r.resumed) std::printf("%-24s complete (skipped)\n", r.name.c_str());
      else std::printf("%-24s %-14s frames %d used / %d skipped, %d detections, %d obstacles\n", r.name.c_str(), r.status.c_str(),
                       r.frames_used, r.frames_skipped, r.detections, r.obstacles);
    }
    const double total = detect_s + mapping_s + planning_s;
    if (frames > 0)
      std::printf("time: detect %.2f s, mapping %.2f s, planning %.2f s; %.2f frames/s\n", detect_s, mapping_s, planning_s,
                  total > 0 ? frames / total : 0.0);
    std::printf("outputs: %s/<sequence>/{path.json, obstacles.json, map.bt}\n", o.out.c_str());
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

MissionFile loadMissionFile(const std::string& file) {
  MissionFile m;
  loadMission(file, m.start, m.goal, m.home);
  return m;
}

void addRunCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand("run", "Frames + telemetry -> 3D obstacle map -> G-APF path, per sequence");
  sub->add_option("--input", o->input, "A folder of images, a video, or a folder of sequences (batch)")->required();
  sub->add_option("--model", o->model, "YOLOv8 detection model (.onnx); default: the bundled models/gapf-yolov8n.onnx");
  sub->add_option("--out", o->out, "Output folder: OUT/<sequence>/{path.json, obstacles.json, map.bt}")->capture_default_str();
  sub->add_option("--class-map", o->class_map, "Class map JSON (model class -> tree|pole|sign|building|discard)");
  sub->add_option("--telemetry", o->telemetry, "Pose file (.jsonl/.csv), DJI .srt or a folder of DJI photos (default: found beside the frames, else the photos' own metadata)");
  sub->add_option("--pose", o->pose, "One fixed pose for every frame: ALT[,PITCH[,HEADING[,ROLL]]] (m, deg, deg, deg); with --telemetry: the angles it lacks");
  o->srt.add(*sub, mapping::SrtConfig{}, {"altitude_m"});
  sub->add_option("--camera", o->camera, "Camera intrinsics JSON (default: camera.json beside the frames)");
  o->run_settings.add(*sub, RunConfig{}, {"hfov_deg"});
  sub->add_option("--home", o->home, "Home point LAT,LON[,GROUND_ALT]: origin of the local ENU frame");
  sub->add_option("--start", o->start, "Start E,N,U [m] in the local frame");
  sub->add_option("--goal", o->goal, "Goal E,N,U [m] in the local frame");
  sub->add_option("--start-geo", o->start_geo, "Start LAT,LON,ALT (ALT relative to home)");
  sub->add_option("--goal-geo", o->goal_geo, "Goal LAT,LON,ALT (ALT relative to home)");
  sub->add_option("--mission", o->mission, "Mission JSON with start and goal");
  o->run_settings.add(*sub, RunConfig{}, {"planner", "seed", "time_limit_s", "safety_radius", "map_margin_m", "k_sigma"});
  sub->add_option("--dem", o->dem, "Digital elevation model (GeoTIFF or any raster GDAL reads): the ground's heights (default: flat at the take-off height)");
  sub->add_option("--config", o->config,
                  "Configuration JSON (lift, fusion, srt, attitude, resolve, octomap: mapping/README.md \"Settings\"; "
                  "detect: detect/README.md \"Settings\")");
  o->pose_noise.add(*sub, mapping::PoseNoise{}, {"gps_sigma_m", "heading_sigma_deg"});
  o->detector.add(*sub, detect::DetectorConfig{}, {"conf"});
  addDetectorSpeedOptions(*sub, o->detector, o->tiles, o->threads);
  o->run_settings.add(*sub, RunConfig{}, {"frame_step", "read_ahead"});
  sub->add_option("--keyframes", o->keyframes,
                  "Frames to detect: auto (by motion: moved > B m, turned > T deg, footprint overlap < O; auto:B,T,O sets them), all, "
                  "step:K (default auto)");
  sub->add_option("--shard", o->shard, "k/n: process only the sequences of shard k of n (Slurm/Kubernetes array jobs)");
  sub->add_option("--export", o->exports, "Also write OUT/<sequence>/path.<ext> in these formats: plan,wpl,geojson,kml,csv,html");
  addQuietFlag(*sub, o->quiet);
  sub->add_flag("--allow-unobserved", o->allow_unobserved,
                "Accept a path over ground no frame observed, or a sequence with most frames skipped (README \"Coverage\")");
  sub->add_flag("--force", o->force, "Rerun sequences whose outputs are complete");
  addNoTimingsFlag(*sub, o->timings, "path.json");
  sub->callback([o, &ctx] { ctx.exit_code = runCommand(*o); });
}

}  // namespace gapf::pipeline
