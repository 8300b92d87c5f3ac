// gapf-bench-map: a generated W x W m world with N obstacles (trees, poles, signs, buildings), a
// straight route of L m at H m flown by a camera (one frame every --spacing m), and gapf run's
// mapping on it: synthetic detections (the obstacles' projected boxes) are lifted and fused frame
// by frame, then map.bt is written. Then the planning that reads maps: the voxel world from
// map.bt (gapf plan with a .bt) and G-APF along the route; also the same on a map of every true
// obstacle of the world. Prints peak RSS (getrusage), mapping and planning time, and mapping time
// against detection time for the same frames (per-frame detection time from --detect-ms, default:
// detect/README.md's gapf-bench-detect figure). Targets: peak RSS <= 2 GB,
// mapping <= 10% of detection.
#include "gapf/common/log.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/voxel_world.hpp"
#include "gapf/scene/scatter_world.hpp"

#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace gapf;
namespace fs = std::filesystem;
namespace gp = gapf::planning;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KB on Linux
}

struct PlanFigures {
  double load_s = 0.0, solve_s = 0.0, length = 0.0;
  std::string status;
  std::size_t tiles = 0, field_cells = 0, occupied = 0;
};

PlanFigures planOnBt(const fs::path& bt, const Vec3& start, const Vec3& goal, double radius, double limit_s) {
  PlanFigures f;
  auto t0 = Clock::now();
  gapf::world::VoxelWorldConfig cfg;
  cfg.eager_distance_field = false;
  const gapf::world::VoxelWorld world = gapf::world::VoxelWorld::fromBt(bt, cfg);
  f.load_s = since(t0);
  t0 = Clock::now();
  auto planner = gp::makePlanner("gapf");
  const gp::PlanResult r = planner->solve(gp::PlanningProblem{&world, &world, start, goal, radius, 1},
                                          gp::StopCondition::after(std::chrono::duration<double>(limit_s)));
  f.solve_s = since(t0);
  f.length = r.length;
  f.status = std::string(gp::toString(r.status));
  f.tiles = world.distanceTilesBuilt();
  f.field_cells = world.distanceFieldCells();
  f.occupied = world.occupiedVoxelCount();
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gapf-bench-map: mapping and planning on a generated kilometre world"};
  int count = 500;
  double size = 1000.0, height = 100.0, route = 1000.0, spacing = 2.0, resolution = 0.2, detect_ms = 105.85;
  double pitch = -70.0, radius = 0.3, limit_s = 60.0;
  int width = 1920, image_h = 1080;
  std::uint64_t seed = 1;
  std::string out = "bench-map-out";
  app.add_option("--obstacles", count, "obstacles in the world")->check(CLI::PositiveNumber);
  app.add_option("--size", size, "world edge [m]")->check(CLI::PositiveNumber);
  app.add_option("--height", height, "flight height [m]")->check(CLI::PositiveNumber);
  app.add_option("--route", route, "route length [m] (straight, across the world's middle)")->check(CLI::PositiveNumber);
  app.add_option("--spacing", spacing, "metres between frames (2: 4 m/s at 2 frames/s)")->check(CLI::PositiveNumber);
  app.add_option("--pitch", pitch, "camera pitch [deg]");
  app.add_option("--resolution", resolution, "map.bt voxel edge [m] (gapf run's default)")->check(CLI::PositiveNumber);
  app.add_option("--detect-ms", detect_ms,
                 "detection time per frame [ms] (default: detect/README.md, gapf-bench-detect, gapf-yolov8n.onnx "
                 "at 640, 1920x1080 frames: preprocess 1.25 + forward 104.5 + postprocess 0.10)");
  app.add_option("--time-limit", limit_s, "planning time limit [s]")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "world seed");
  app.add_option("--out", out, "output folder (map.bt files)");
  CLI11_PARSE(app, argc, argv);
  log::setLevel(log::Level::Warn);

  const std::vector<gapf::Obstacle> world = scene::scatterWorld(count, size, seed, "B");
  const double y_route = 0.5 * size, x0 = 0.5 * (size - route);
  const Vec3 start(x0, y_route, height), goal(x0 + route, y_route, height);
  const int frames = static_cast<int>(route / spacing) + 1;
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(width, image_h, 75.0);
  fs::create_directories(out);
  std::printf("world: %d obstacles over %.0f x %.0f m, route %.0f m at %.0f m, %d frames of %dx%d (pitch %.0f deg), "
              "map voxels %.2f m\n",
              count, size, size, route, height, frames, width, image_h, pitch, resolution);

  // Mapping as gapf run does it: per frame lift + fuse (the synthetic detections are made outside
  // the timer), then the fused obstacles, the planning volume and map.bt.
  mapping::LiftConfig lift;
  mapping::ObstacleMapper mapper(k, lift);
  std::vector<Vec3> cameras;
  double mapping_s = 0.0;
  int detections = 0;
  for (int i = 0; i < frames; ++i) {
    mapping::FramePose pose;
    pose.p_W = Vec3(x0 + i * spacing, y_route, height);
    pose.heading_deg = 90.0;  // east, along the route
    pose.pitch_deg = pitch;
    const Transform T_W_C = mapping::cameraPoseOf(pose);
    std::vector<mapping::Detection2D> dets;
    for (const gapf::Obstacle& o : world) {
      if ((o.p_W.head<2>() - pose.p_W->head<2>()).norm() > 400.0) continue;
      const auto b = mapping::projectedBox(o, k, T_W_C, o.shape == gapf::Shape::Sphere ? std::optional<double>(0.0) : std::nullopt);
      if (!b || b->x1 < 0 || b->y1 < 0 || b->x2 >= width || b->y2 >= image_h) continue;
      dets.push_back(mapping::Detection2D{b->x1, b->y1, b->x2, b->y2, o.cls, o.confidence});
    }
    detections += static_cast<int>(dets.size());
    const auto t0 = Clock::now();
    cameras.push_back(T_W_C.translation());
    mapper.addFrame(i, T_W_C, dets);
    mapping_s += since(t0);
  }
  const double lift_fuse_s = mapping_s;
  auto t0 = Clock::now();
  const std::vector<gapf::Obstacle> fused = mapping::planningObstacles(mapper.obstacles());
  std::vector<Vec3> points = cameras;
  for (Vec3& p : points) p.z() = 0.0;  // gapf run's planning volume: cameras widen it horizontally only
  points.push_back(start);
  points.push_back(goal);
  const gapf::Aabb bounds = mapping::mapBounds(fused, points, 5.0, 0.0);
  const fs::path bt = fs::path(out) / "map.bt";
  mapping::writeObstacleMap(fused, bounds, bt, resolution);
  const double write_s = since(t0);
  mapping_s += write_s;
  const double detect_s = frames * detect_ms / 1000.0;
  const double rss_mapping = peakRssMb();
  std::printf("mapping: %d detections -> %zu fused obstacles; lift + fuse %.3f s, map.bt %.3f s (%.1f MB + sidecar "
              "%.1f MB), total %.3f s = %.2f ms/frame\n",
              detections, fused.size(), lift_fuse_s, write_s, fs::file_size(bt) / 1e6,
              fs::file_size(gapf::world::VoxelWorld::sidecarPath(bt)) / 1e6, mapping_s, 1000.0 * mapping_s / frames);
  std::printf("detection for the same %d frames: %.1f s (%.2f ms/frame, --detect-ms)\n", frames, detect_s, detect_ms);
  std::printf("mapping / detection: %.2f%% (target <= 10%%)\n", 100.0 * mapping_s / detect_s);
  std::printf("peak RSS after mapping: %.0f MB\n", rss_mapping);

  // Planning on the map as gapf run does (primitive world of the fused obstacles) and as
  // gapf plan does on map.bt (the voxel world).
  t0 = Clock::now();
  {
    const gapf::world::PrimitiveWorld prim(bounds, fused);
    auto planner = gp::makePlanner("gapf");
    const gp::PlanResult r = planner->solve(gp::PlanningProblem{&prim, &prim, start, goal, radius, 1},
                                            gp::StopCondition::after(std::chrono::duration<double>(limit_s)));
    std::printf("planning (gapf run: primitive world of the fused obstacles): %s, %.1f m, %.3f s\n",
                std::string(gp::toString(r.status)).c_str(), r.length, since(t0));
  }
  const PlanFigures mapped = planOnBt(bt, start, goal, radius, limit_s);
  std::printf("planning (gapf plan on map.bt: voxel world): load %.3f s, G-APF %.3f s, %s, %.1f m; %zu occupied voxels, "
              "%zu field tiles built (%zu cells)\n",
              mapped.load_s, mapped.solve_s, mapped.status.c_str(), mapped.length, mapped.occupied, mapped.tiles,
              mapped.field_cells);
  std::printf("peak RSS after planning: %.0f MB\n", peakRssMb());

  // The whole world mapped (every true obstacle): the memory case of a full survey.
  t0 = Clock::now();
  const gapf::Aabb full{Vec3(0, 0, 0), Vec3(size, size, height + 5.0)};
  const fs::path full_bt = fs::path(out) / "truth.bt";
  mapping::writeObstacleMap(world, full, full_bt, resolution);
  const double full_write_s = since(t0);
  const PlanFigures truth = planOnBt(full_bt, start, goal, radius, limit_s);
  std::printf("all %d obstacles: map.bt %.3f s (%.1f MB + sidecar %.1f MB); voxel world load %.3f s, G-APF %.3f s, %s, "
              "%.1f m; %zu occupied voxels, %zu field tiles built (%zu cells)\n",
              count, full_write_s, fs::file_size(full_bt) / 1e6, fs::file_size(gapf::world::VoxelWorld::sidecarPath(full_bt)) / 1e6,
              truth.load_s, truth.solve_s, truth.status.c_str(), truth.length, truth.occupied, truth.tiles,
              truth.field_cells);
  const double rss = peakRssMb();
  std::printf("peak RSS: %.0f MB (target <= 2048 MB)\n", rss);
  return 0;
}
