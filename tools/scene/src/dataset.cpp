#include "gapf/scene/dataset.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/scene/formats.hpp"
#include "gapf/scene/world_json.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <stdexcept>

namespace gapf::scene {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::string encodeJpeg(const cv::Mat& bgr, int quality) {
  std::vector<uchar> buf;
  if (!cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw std::runtime_error("JPEG encoding failed");
  return std::string(buf.begin(), buf.end());
}

json poseJson(const FrameSample& f) {
  const Vec3 p = f.T_W_C.translation();
  return {{"enu", {p.x(), p.y(), p.z()}},
          {"heading_deg", f.heading_deg},
          {"pitch_deg", f.pitch_deg},
          {"roll_deg", f.roll_deg}};
}

// Highest object top within `margin` of (x, y): the camera must stay clear of it.
double topNear(const SceneWorld& w, double x, double y, double margin) {
  double top = 0.0;
  auto near = [&](double lx, double ly, double hx, double hy) {
    return x > lx - margin && x < hx + margin && y > ly - margin && y < hy + margin;
  };
  for (const auto& o : toObstacles(w)) {
    const gapf::Aabb b = o.bounds();
    if (near(b.min.x(), b.min.y(), b.max.x(), b.max.y())) top = std::max(top, b.max.z());
  }
  return top;
}

void validate(const DatasetConfig& c) {
  if (c.out.empty()) throw std::invalid_argument("dataset: --out is required");
  if (c.count < 1) throw std::invalid_argument("dataset: --count must be >= 1");
  if (c.size < 32 || c.size > 4096) throw std::invalid_argument("dataset: --size must be in 32..4096");
  if (c.world_per_frames < 1) throw std::invalid_argument("dataset: --world-per-frames must be >= 1");
  if (c.supersample < 1 || c.supersample > 4) throw std::invalid_argument("dataset: --supersample must be 1..4");
}

}  // namespace

std::uint64_t datasetWorldSeed(const DatasetConfig& cfg, int index) {
  return deriveSeed(cfg.seed ^ 0x5CE9E5EEDull, static_cast<std::uint64_t>(index / cfg.world_per_frames));
}

DatasetConfig realStyle(DatasetConfig c) {
  c.realistic = true;
  c.world = townWorldGenConfig();
  c.altitude_min = 20.0, c.altitude_max = 150.0;
  c.pitch_min = -90.0, c.pitch_max = -20.0;
  c.hfov_min = 60.0, c.hfov_max = 85.0;
  c.jpeg_quality_min = 45, c.jpeg_quality_max = 95;
  return c;
}

FrameSample sampleDatasetFrame(const DatasetConfig& cfg, const SceneWorld& world, int index) {
  FrameSample f;
  f.world_seed = datasetWorldSeed(cfg, index);
  f.frame_seed = deriveSeed(cfg.seed, static_cast<std::uint64_t>(index));
  std::mt19937_64 rng(f.frame_seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double hfov = uni(cfg.hfov_min, cfg.hfov_max);
  int height = cfg.size;
  if (cfg.realistic) {
    // Drone photos are 16:9 or 4:3; the trainer letterboxes them like gapf detect does.
    const double a = uni(0.0, 1.0);
    height = a < 0.5 ? cfg.size * 9 / 16 : a < 0.7 ? cfg.size * 3 / 4 : cfg.size;
  }
  f.K = CameraIntrinsics::fromHorizontalFov(cfg.size, height, hfov);
  f.altitude = uni(cfg.altitude_min, cfg.altitude_max);
  // A third of the frames near nadir (mapping flights), the rest oblique.
  f.pitch_deg = uni(0.0, 1.0) < 0.33 ? uni(-90.0, -75.0) : uni(cfg.pitch_min, cfg.pitch_max);
  f.heading_deg = uni(0.0, 360.0);
  f.roll_deg = uni(-3.0, 3.0);
  // Aim the optical axis at an object most of the time, else anywhere in the area.
  const auto obstacles = toObstacles(world);
  Eigen::Vector2d target(uni(world.area.min.x(), world.area.max.x()), uni(world.area.min.y(), world.area.max.y()));
  if (!obstacles.empty() && uni(0.0, 1.0) < 0.75) {
    const auto& o = obstacles[std::uniform_int_distribution<size_t>(0, obstacles.size() - 1)(rng)];
    target = Eigen::Vector2d(o.p_W.x() + uni(-8, 8), o.p_W.y() + uni(-8, 8));
  }
  const double back = f.altitude * std::cos(-f.pitch_deg * kDegToRad) / std::sin(-f.pitch_deg * kDegToRad);
  const double h = f.heading_deg * kDegToRad;
  Vec3 p(target.x() - std::sin(h) * back, target.y() - std::cos(h) * back, f.altitude);
  p.z() = std::max(p.z(), topNear(world, p.x(), p.y(), 3.0) + 4.0);
  f.altitude = p.z();
  f.T_W_C = cameraPose(p, f.heading_deg, f.pitch_deg, f.roll_deg);
  f.render = cfg.realistic ? randomRealRenderConfig(rng) : randomRenderConfig(rng);
  f.render.supersample = cfg.supersample;
  f.jpeg_quality = static_cast<int>(std::lround(uni(cfg.jpeg_quality_min, cfg.jpeg_quality_max)));
  return f;
}

void writeDataset(const DatasetConfig& cfg) {
  validate(cfg);
  const fs::path images = cfg.out / "images", labels = cfg.out / "labels", meta = cfg.out / "meta";
  fs::create_directories(images);
  fs::create_directories(labels);
  fs::create_directories(meta);
  writeFileAtomically(cfg.out / "classes.txt", "tree\npole\nsign\nbuilding\n");

  const auto start = std::chrono::steady_clock::now();
  int done_now = 0, skipped = 0;
  long n_boxes = 0;
  std::uint64_t cached_seed = 0;
  bool have_world = false;
  SceneWorld world;
  const int report_every = std::max(1, std::min(100, cfg.count / 50));
  for (int i = 0; i < cfg.count; ++i) {
    const std::string stem = fmt::format("{:06d}", i);
    if (fs::exists(labels / (stem + ".txt")) && fs::exists(meta / (stem + ".json"))) {
      ++skipped;
      continue;
    }
    const std::uint64_t wseed = datasetWorldSeed(cfg, i);
    if (!have_world || wseed != cached_seed) {
      world = generateWorld(cfg.world, wseed);
      cached_seed = wseed;
      have_world = true;
    }
    FrameSample f = sampleDatasetFrame(cfg, world, i);
    f.render.threads = cfg.threads;
    const RenderedFrame r = render(world, f.K, f.T_W_C, f.render, f.frame_seed);
    writeFileAtomically(images / (stem + ".jpg"), encodeJpeg(r.bgr, f.jpeg_quality));
    json m = {{"index", i},
              {"image", "images/" + stem + ".jpg"},
              {"label", "labels/" + stem + ".txt"},
              {"camera", cameraToJson(f.K)},
              {"pose", poseJson(f)},
              {"world_seed", f.world_seed},
              {"frame_seed", f.frame_seed},
              {"boxes", json::array()}};
    for (const auto& b : r.boxes) m["boxes"].push_back(boxToJson(b));
    writeFileAtomically(meta / (stem + ".json"), m.dump() + "\n");
    // The label is written last: its presence marks the frame complete.
    writeFileAtomically(labels / (stem + ".txt"), yoloLabels(r.boxes, f.K.width, f.K.height));
    n_boxes += static_cast<long>(r.boxes.size());
    ++done_now;
    if (done_now % report_every == 0 || i + 1 == cfg.count) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = done_now / std::max(secs, 1e-9);
      const int left = cfg.count - i - 1;
      log::info("dataset {}: {}/{} frames ({:.1f} %), {:.2f} frames/s, {:.0f} s left, {:.1f} boxes/frame",
                cfg.out.string(), i + 1, cfg.count, 100.0 * (i + 1) / cfg.count, rate, left / rate,
                static_cast<double>(n_boxes) / done_now);
    }
  }
  if (skipped > 0) log::info("dataset {}: {} frames already present (resumed)", cfg.out.string(), skipped);

  // boxes.jsonl: one meta line per frame, in frame order.
  writeFileAtomically(cfg.out / "boxes.jsonl", [&](std::ostream& os) {
    for (int i = 0; i < cfg.count; ++i) os << readFile(meta / fmt::format("{:06d}.json", i));
  });
  json summary = {{"format", "gapf-scene-dataset"},
                  {"version", 1},
                  {"count", cfg.count},
                  {"seed", cfg.seed},
                  {"size", cfg.size},
                  {"world_per_frames", cfg.world_per_frames},
                  {"supersample", cfg.supersample},
                  {"style", cfg.realistic ? "real" : "classic"},
                  {"classes", {"tree", "pole", "sign", "building"}}};
  writeFileAtomically(cfg.out / "dataset.json", summary.dump(2) + "\n");
}

// ---- sequence ---------------------------------------------------------------------------------

namespace {

std::string datetimeAt(const std::string& start, double t) {
  std::tm tm{};
  if (std::sscanf(start.c_str(), "%d-%d-%d %d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec) != 6)
    throw std::invalid_argument("sequence: start time must be \"YYYY-MM-DD HH:MM:SS\", got \"" + start + "\"");
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const std::time_t base = timegm(&tm);
  const long us_total = std::lround(t * 1e6);
  const std::time_t now = base + us_total / 1000000;
  const long us = us_total % 1000000;
  std::tm out{};
  gmtime_r(&now, &out);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &out);
  return fmt::format("{},{:03d},{:03d}", buf, us / 1000, us % 1000);
}

}  // namespace

void writeSequence(const SequenceConfig& cfg) {
  if (cfg.out.empty()) throw std::invalid_argument("sequence: --out is required");
  if (cfg.frames < 1) throw std::invalid_argument("sequence: --frames must be >= 1");
  if (!(cfg.altitude > 0.0)) throw std::invalid_argument("sequence: --altitude must be positive");
  if (!(cfg.fps > 0.0)) throw std::invalid_argument("sequence: --fps must be positive");
  if (cfg.pitch_deg > -5.0 || cfg.pitch_deg < -90.0)
    throw std::invalid_argument("sequence: --pitch must be in -90..-5 (degrees, -90 = nadir)");
  const SceneWorld world = cfg.world_file.empty() ? generateWorld(cfg.world, deriveSeed(cfg.seed, 0))
                                                  : loadWorld(cfg.world_file);
  const CameraIntrinsics K = CameraIntrinsics::fromHorizontalFov(cfg.width, cfg.height, cfg.hfov_deg);
  K.validate();
  std::mt19937_64 rng(deriveSeed(cfg.seed, 1));
  RenderConfig rc = randomRenderConfig(rng);
  rc.supersample = cfg.supersample;
  rc.threads = cfg.threads;
  rc.blur_sigma_px = std::min(rc.blur_sigma_px, 0.6);

  const GeographicLib::LocalCartesian local(cfg.home_lat, cfg.home_lon, cfg.home_alt);
  const double h = cfg.heading_deg * kDegToRad;
  const Vec3 fwd(std::sin(h), std::cos(h), 0.0);
  const double length = cfg.speed * (cfg.frames - 1) / cfg.fps;
  const double look_ahead = cfg.altitude * std::cos(-cfg.pitch_deg * kDegToRad) / std::sin(-cfg.pitch_deg * kDegToRad);
  // The viewed ground track is centred on the area centre.
  const Vec3 centre = world.area.centre();
  const Vec3 start = Vec3(centre.x(), centre.y(), cfg.altitude) - fwd * (0.5 * length + look_ahead);
  // A turning flight: heading theta(t) = h + w t, position from the closed-form integral of the
  // velocity v (sin theta, cos theta); shifted so the mean viewed ground point is the area centre.
  const double w = cfg.turn_rate_deg_s * kDegToRad;
  auto arc = [&](double t) {
    const double th = h + w * t;
    return Vec3(cfg.speed / w * (std::cos(h) - std::cos(th)), cfg.speed / w * (std::sin(th) - std::sin(h)), cfg.altitude);
  };
  Vec3 arc_shift = Vec3::Zero();
  if (w != 0.0) {
    for (int i = 0; i < cfg.frames; ++i) {
      const double th = h + w * i / cfg.fps;
      arc_shift += arc(i / cfg.fps) + look_ahead * Vec3(std::sin(th), std::cos(th), 0.0);
    }
    arc_shift = Vec3(centre.x(), centre.y(), 0.0) - arc_shift / cfg.frames;
    arc_shift.z() = 0.0;
  }

  fs::create_directories(cfg.out / "frames");
  saveWorld(cfg.out / "world.json", world);
  writeFileAtomically(cfg.out / "camera.json", cameraToJson(K).dump(2) + "\n");
  std::string poses, gt, srt;
  long boxes = 0;
  const auto t_begin = std::chrono::steady_clock::now();
  for (int i = 0; i < cfg.frames; ++i) {
    const double t = i / cfg.fps;
    PoseAngles pose;
    pose.p_W = w != 0.0 ? Vec3(arc(t) + arc_shift) : Vec3(start + fwd * (cfg.speed * t));
    pose.heading_deg = std::fmod(std::fmod(cfg.heading_deg + cfg.turn_rate_deg_s * (w != 0.0 ? t : 0.0), 360.0) + 360.0, 360.0);
    pose.pitch_deg = cfg.pitch_deg;
    pose.roll_deg = 0.0;
    const Transform T_W_C = cameraPose(pose.p_W, pose.heading_deg, pose.pitch_deg, pose.roll_deg);
    const RenderedFrame r = render(world, K, T_W_C, rc, deriveSeed(cfg.seed, 1000 + i));
    const std::string name = fmt::format("frame_{:04d}.jpg", i);
    writeFileAtomically(cfg.out / "frames" / name, encodeJpeg(r.bgr, cfg.jpeg_quality));
    GeoPoint geo;
    local.Reverse(pose.p_W.x(), pose.p_W.y(), pose.p_W.z(), geo.lat, geo.lon, geo.alt);
    nlohmann::ordered_json line = {{"frame", name},
                 {"t", t},
                 {"enu", {pose.p_W.x(), pose.p_W.y(), pose.p_W.z()}},
                 {"heading_deg", pose.heading_deg},
                 {"pitch_deg", pose.pitch_deg},
                 {"roll_deg", pose.roll_deg},
                 {"lat", geo.lat},
                 {"lon", geo.lon},
                 {"alt", geo.alt},
                 {"rel_alt", pose.p_W.z()}};
    poses += line.dump() + "\n";
    json g = {{"frame", name}, {"boxes", json::array()}};
    for (const auto& b : r.boxes) g["boxes"].push_back(boxToJson(b));
    boxes += static_cast<long>(r.boxes.size());
    gt += g.dump() + "\n";
    // 35 mm equivalent focal length of the simulated lens (DJI writes focal_len in mm).
    const double focal35 = 36.0 * K.fx / K.width;
    srt += srtBlock(i + 1, t, (i + 1) / cfg.fps, datetimeAt(cfg.start_time, t), geo, pose.p_W.z(), pose, focal35);
    if ((i + 1) % 10 == 0 || i + 1 == cfg.frames) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
      log::info("sequence {}: {}/{} frames, {:.2f} s/frame", cfg.out.string(), i + 1, cfg.frames, secs / (i + 1));
    }
  }
  writeFileAtomically(cfg.out / "poses.jsonl", poses);
  writeFileAtomically(cfg.out / "gt_boxes.jsonl", gt);
  writeFileAtomically(cfg.out / "telemetry.srt", srt);
  writeFileAtomically(cfg.out / "obstacles.json", truthObstaclesToJson(toObstacles(world)).dump(1) + "\n");
  log::info("sequence {}: {} frames, {} ground-truth boxes", cfg.out.string(), cfg.frames, boxes);
}

}  // namespace gapf::scene
