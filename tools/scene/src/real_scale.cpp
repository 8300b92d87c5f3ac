#include "gapf/scene/real_scale.hpp"
#include "gapf/scene/gauss_markov.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/scene/formats.hpp"
#include "gapf/scene/world_json.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <fstream>
#include <optional>
#include <random>
#include <stdexcept>

namespace gapf::scene {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using gapf::scene::GaussMarkov;

std::string datetimeAt(double t) {
  // 2024-06-01 10:00:00 plus t seconds, DJI's "YYYY-MM-DD HH:MM:SS,mmm,uuu".
  const long us_total = std::lround(t * 1e6);
  const long s = us_total / 1000000, us = us_total % 1000000;
  char buf[64];
  std::snprintf(buf, sizeof buf, "2024-06-01 10:%02ld:%02ld,%03ld,%03ld", s / 60, s % 60, us / 1000, us % 1000);
  return buf;
}

}  // namespace

void writeRealScaleSample(const RealScaleConfig& cfg) {
  if (cfg.out.empty()) throw std::invalid_argument("real-scale: --out is required");
  if (cfg.frames < 2) throw std::invalid_argument("real-scale: --frames must be >= 2");
  if (!(cfg.length_m > 0.0) || !(cfg.fps > 0.0) || !(cfg.strip_width_m > 20.0))
    throw std::invalid_argument("real-scale: --length and --fps must be positive, --strip-width above 20 m");
  if (!(cfg.gps_sigma_m >= 0.0) || !(cfg.heading_sigma_deg >= 0.0) || !(cfg.altitude_sigma_m >= 0.0))
    throw std::invalid_argument("real-scale: noise sigmas must be >= 0");
  const fs::path truth = cfg.out / "truth";

  // 1. The flight with exact poses, through the bundled sample's writer. The world is a strip
  // along the line (north), with the default generator's object density.
  SequenceConfig seq;
  seq.out = truth;
  seq.frames = cfg.frames;
  seq.seed = cfg.seed;
  seq.width = cfg.width;
  seq.height = cfg.height;
  seq.hfov_deg = cfg.hfov_deg;
  seq.altitude = cfg.altitude_m;
  seq.pitch_deg = cfg.pitch_deg;
  seq.heading_deg = 0.0;
  seq.fps = cfg.fps;
  seq.speed = cfg.length_m / (cfg.frames - 1) * cfg.fps;
  seq.supersample = cfg.supersample;
  seq.threads = cfg.threads;
  const double density = cfg.strip_width_m * (cfg.length_m + 60.0) / (140.0 * 140.0);
  WorldGenConfig& w = seq.world;
  w.size_x = cfg.strip_width_m;
  w.size_y = cfg.length_m + 60.0;
  auto scale = [&](int& lo, int& hi) {
    lo = static_cast<int>(std::lround(lo * density));
    hi = static_cast<int>(std::lround(hi * density));
  };
  scale(w.min_buildings, w.max_buildings);
  scale(w.min_trees, w.max_trees);
  scale(w.min_poles, w.max_poles);
  scale(w.min_signs, w.max_signs);
  scale(w.min_cars, w.max_cars);
  w.min_roads = 1;
  w.max_roads = 3;
  writeSequence(seq);
  fs::copy_file(truth / "camera.json", cfg.out / "camera.json", fs::copy_options::overwrite_existing);

  // 2. The MP4 (mp4v, as OpenCV's FFmpeg backend writes it), from the rendered frames.
  const fs::path video = cfg.out / (cfg.name + ".mp4");
  const fs::path tmp = cfg.out / ("." + cfg.name + ".tmp.mp4");
  {
    cv::VideoWriter writer(tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), cfg.fps, cv::Size(cfg.width, cfg.height));
    if (!writer.isOpened()) throw std::runtime_error(tmp.string() + ": cannot open an mp4v video writer (OpenCV videoio)");
    for (int i = 0; i < cfg.frames; ++i) {
      const fs::path f = truth / "frames" / fmt::format("frame_{:04d}.jpg", i);
      const cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (bgr.empty()) throw std::runtime_error(f.string() + ": cannot read the rendered frame");
      writer.write(bgr);
    }
  }
  fs::rename(tmp, video);
  if (!cfg.keep_frames) fs::remove_all(truth / "frames");

  // 3. The telemetry as the aircraft would record it: true poses plus drifting errors.
  std::mt19937_64 rng(deriveSeed(cfg.seed, 77));
  const double dt = 1.0 / cfg.fps;
  GaussMarkov ge(cfg.gps_sigma_m, cfg.gps_tau_s, dt, rng), gn(cfg.gps_sigma_m, cfg.gps_tau_s, dt, rng);
  GaussMarkov gz(cfg.altitude_sigma_m, cfg.altitude_tau_s, dt, rng), gh(cfg.heading_sigma_deg, cfg.heading_tau_s, dt, rng);
  std::ifstream poses(truth / "poses.jsonl");
  if (!poses) throw std::runtime_error((truth / "poses.jsonl").string() + ": cannot read");
  const GeographicLib::LocalCartesian local(seq.home_lat, seq.home_lon, seq.home_alt);
  std::string line, srt, noise;
  for (int i = 0; std::getline(poses, line); ++i) {
    const json p = json::parse(line);
    const double t = p.at("t");
    const double de = ge.next(), dn = gn.next(), dz = gz.next(), dh = gh.next();
    PoseAngles pose;
    const auto enu = p.at("enu").get<std::vector<double>>();
    pose.p_W = Vec3(enu[0] + de, enu[1] + dn, enu[2] + dz);
    pose.heading_deg = std::fmod(p.at("heading_deg").get<double>() + dh + 360.0, 360.0);
    pose.pitch_deg = p.at("pitch_deg");
    pose.roll_deg = p.at("roll_deg");
    GeoPoint geo;
    local.Reverse(pose.p_W.x(), pose.p_W.y(), pose.p_W.z(), geo.lat, geo.lon, geo.alt);
    const double focal35 = 36.0 * (0.5 * cfg.width / std::tan(0.5 * cfg.hfov_deg * M_PI / 180.0)) / cfg.width;
    srt += srtBlock(i + 1, t, t + dt, datetimeAt(t), geo, pose.p_W.z(), pose, focal35);
    noise += json{{"frame", i}, {"t", t}, {"d_enu_m", {de, dn, dz}}, {"d_heading_deg", dh}}.dump() + "\n";
  }
  writeFileAtomically(cfg.out / (cfg.name + ".SRT"), srt);
  writeFileAtomically(truth / "noise.jsonl", noise);
  nlohmann::ordered_json noise_model = {
      {"format", "gapf-scene-real-scale"},
      {"version", 1},
      {"seed", cfg.seed},
      {"frames", cfg.frames},
      {"length_m", cfg.length_m},
      {"altitude_m", cfg.altitude_m},
      {"pitch_deg", cfg.pitch_deg},
      {"hfov_deg", cfg.hfov_deg},
      {"size", {cfg.width, cfg.height}},
      {"fps", cfg.fps},
      {"noise", {{"gps_sigma_m", cfg.gps_sigma_m}, {"gps_tau_s", cfg.gps_tau_s},
                 {"altitude_sigma_m", cfg.altitude_sigma_m}, {"altitude_tau_s", cfg.altitude_tau_s},
                 {"heading_sigma_deg", cfg.heading_sigma_deg}, {"heading_tau_s", cfg.heading_tau_s}}}};
  writeFileAtomically(truth / "sample.json", noise_model.dump(2) + "\n");

  // 4. A mission along the line, low (8 m), over the viewed ground: the path has to get past
  // whatever stands on the line.
  // The viewed ground runs from about -length/2 to +length/2 (writeSequence centres it). Each
  // end is the point nearest the nominal one (on the line, 10 m inside) that keeps
  // kMissionClearance from every true obstacle: a mission must not start inside a building.
  constexpr double kMissionClearance = 8.0;
  const std::vector<gapf::Obstacle> gt = toObstacles(loadWorld(truth / "world.json"));
  auto freePoint = [&](double y_nominal) {
    const Vec3 nominal(0.0, y_nominal, 8.0);
    std::optional<Vec3> best;
    for (double dy = -30.0; dy <= 30.0; dy += 1.0)
      for (double x = -30.0; x <= 30.0; x += 1.0) {
        const Vec3 p(x, y_nominal + dy, 8.0);
        if (best && (p - nominal).norm() >= (*best - nominal).norm()) continue;
        bool free = true;
        for (const auto& o : gt) free = free && gapf::surfaceDistance(o, p).distance >= kMissionClearance;
        if (free) best = p;
      }
    if (!best) throw std::runtime_error("real-scale: no free start/goal point near y = " + std::to_string(y_nominal));
    return *best;
  };
  const Vec3 p0 = freePoint(-0.5 * cfg.length_m + 10.0), p1 = freePoint(0.5 * cfg.length_m - 10.0);
  nlohmann::ordered_json mission = {
      {"description", "Start and goal of the real-scale sample: 8 m above the ground near the ends of the flight line, 8 m from "
                      "every true obstacle (ENU, origin = home)"},
      {"start", {{"enu", {p0.x(), p0.y(), p0.z()}}}},
      {"goal", {{"enu", {p1.x(), p1.y(), p1.z()}}}},
      {"home", {{"lat", seq.home_lat}, {"lon", seq.home_lon}, {"alt", seq.home_alt}}}};
  writeFileAtomically(cfg.out / "mission.json", mission.dump(2) + "\n");
  log::info("real-scale sample {}: {} frames, {} and {}", cfg.out.string(), cfg.frames, video.string(),
            (cfg.out / (cfg.name + ".SRT")).string());
}

}  // namespace gapf::scene
