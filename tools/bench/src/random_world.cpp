// Benchmark scenarios and the independent path check.
#include "bench.hpp"
#include "independent_checker.hpp"

#include "gapf/planning/json_adapter.hpp"
#include "gapf/world/movingai.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/world/voxel_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace gapf::bench {

using gapf::Shape;

BenchScenario loadSpecScenario(const std::filesystem::path& file) {
  const planning::Scenario sc = planning::loadScenario(file);
  if (sc.map) throw std::invalid_argument(file.string() + ": gapf-bench reads primitive scenarios only");
  BenchScenario s;
  s.name = sc.name;
  s.kind = "spec";
  s.world = std::make_shared<world::PrimitiveWorld>(sc.bounds, sc.obstacles, sc.threat);
  s.obstacles = sc.obstacles;
  s.bounds = sc.bounds;
  s.start_W = sc.start_W;
  s.goal_W = sc.goal_W;
  s.safety_radius = sc.safety_radius;
  s.configs = sc.planners;
  s.obstacle_count = sc.obstacles.size();
  return s;
}

BenchScenario makeRandomScenario(std::size_t n, std::uint64_t seed, double fill) {
  if (n == 0) throw std::invalid_argument("random world: at least one obstacle");
  const Aabb bounds{Vec3(0, 0, 0), Vec3(60, 60, 20)};
  const Vec3 start(1, 1, 1), goal(59, 59, 19);
  const double safety = 0.3;
  const Vec3 extent = bounds.max - bounds.min;
  // The volume each obstacle takes in configuration space (inflated by the safety radius): the
  // free fraction the planners see stays the same whatever the count.
  const double volume_each = fill * extent.prod() / static_cast<double>(n);
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  const ObstacleClass column_classes[] = {ObstacleClass::Pole, ObstacleClass::Sign, ObstacleClass::Building};
  BenchScenario s;
  s.name = "random-" + std::to_string(n);
  s.kind = "random";
  s.bounds = bounds;
  s.start_W = start;
  s.goal_W = goal;
  s.safety_radius = safety;
  while (s.obstacles.size() < n) {
    Obstacle o;
    o.id = "r" + std::to_string(s.obstacles.size() + 1);
    o.confidence = uniform(0.6, 1.0);
    if (s.obstacles.size() % 2 == 0) {
      o.shape = Shape::Sphere;
      o.cls = ObstacleClass::Tree;
      o.radius = std::max(0.05, std::cbrt(volume_each / (4.0 / 3.0 * M_PI)) - safety);
      // Named draws, z first: argument evaluation order is unspecified (GCC drew z, y, x).
      const double z = uniform(0, extent.z());
      const double y = uniform(0, extent.y());
      const double x = uniform(0, extent.x());
      o.p_W = Vec3(x, y, z) + bounds.min;
    } else {
      o.shape = Shape::Column;
      o.cls = column_classes[rng() % 3];
      o.height = uniform(0.3, 1.0) * extent.z();
      o.radius = std::max(0.05, std::sqrt(volume_each / (M_PI * o.height)) - safety);
      const double y = uniform(0, extent.y());  // named draws, y first (GCC's order)
      const double x = uniform(0, extent.x());
      o.p_W = Vec3(x, y, 0.0) + Vec3(bounds.min.x(), bounds.min.y(), bounds.min.z());
    }
    // Start and goal stay free with room to move off them.
    if (gapf::surfaceDistance(o, start).distance < safety + 1.0 || gapf::surfaceDistance(o, goal).distance < safety + 1.0) continue;
    s.obstacles.push_back(o);
  }
  s.world = std::make_shared<world::PrimitiveWorld>(bounds, s.obstacles);
  s.obstacle_count = n;
  return s;
}

VoxelOracle::VoxelOracle(Eigen::Vector3i size, const std::vector<Eigen::Vector3i>& blocked, double resolution)
    : size_(size), res_(resolution) {
  for (const auto& v : blocked) blocked_.insert(key(v.x(), v.y(), v.z()));
}

std::uint64_t VoxelOracle::key(int x, int y, int z) const {
  return (static_cast<std::uint64_t>(x) << 42) | (static_cast<std::uint64_t>(y) << 21) | static_cast<std::uint64_t>(z);
}

double VoxelOracle::clearance(const Vec3& p, double range) const {
  double best = range;
  const int reach = static_cast<int>(std::ceil(range / res_)) + 1;
  const Eigen::Vector3i c(static_cast<int>(std::floor(p.x() / res_)), static_cast<int>(std::floor(p.y() / res_)),
                          static_cast<int>(std::floor(p.z() / res_)));
  for (int x = std::max(0, c.x() - reach); x <= std::min(size_.x() - 1, c.x() + reach); ++x)
    for (int y = std::max(0, c.y() - reach); y <= std::min(size_.y() - 1, c.y() + reach); ++y)
      for (int z = std::max(0, c.z() - reach); z <= std::min(size_.z() - 1, c.z() + reach); ++z) {
        if (!blocked_.count(key(x, y, z))) continue;
        // Distance to the cube [x, x+1) * res (closed), from its definition.
        double s = 0.0;
        const double lo[3] = {x * res_, y * res_, z * res_};
        for (int i = 0; i < 3; ++i) {
          const double d = std::max({0.0, lo[i] - p[i], p[i] - (lo[i] + res_)});
          s += d * d;
        }
        best = std::min(best, std::sqrt(s));
      }
  return best;
}

std::vector<BenchScenario> loadMovingAiScenarios(const std::filesystem::path& scen, std::size_t max_problems, double resolution) {
  const world::MovingAiScenarioFile file = world::loadMovingAiScenario(scen);
  const auto map_path = world::movingAiMapPath(scen, file);
  const world::MovingAiMap map = world::loadMovingAiMap(map_path);
  world::VoxelWorldConfig cfg;
  cfg.resolution = resolution;
  auto world = std::make_shared<world::VoxelWorld>(world::VoxelWorld::fromMovingAiMap(map, cfg));
  auto oracle = std::make_shared<VoxelOracle>(map.size, map.blocked, resolution);
  std::vector<BenchScenario> out;
  // Problems whose start is their goal (optimal length 0) have no length ratio and make Informed
  // RRT*'s sampling ellipse degenerate: left out.
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < file.problems.size(); ++i)
    if (file.problems[i].start != file.problems[i].goal) usable.push_back(i);
  const std::size_t n = usable.size();
  const std::size_t take = std::min(max_problems, n);
  for (std::size_t k = 0; k < take; ++k) {
    const std::size_t i = usable[take == 1 ? n - 1 : k * (n - 1) / (take - 1)];
    const auto& p = file.problems[i];
    BenchScenario s;
    s.name = scen.stem().string() + "#" + std::to_string(i);
    s.kind = "movingai";
    s.world = world;
    s.voxels = oracle;
    s.bounds = world->bounds();
    s.start_W = world::voxelCentre(p.start, resolution);
    s.goal_W = world::voxelCentre(p.goal, resolution);
    s.safety_radius = 0.3 * resolution;
    s.optimal_length = p.optimal_length * resolution;
    s.obstacle_count = map.blocked.size();
    out.push_back(std::move(s));
  }
  return out;
}

PathCheck checkPath(const BenchScenario& s, const std::vector<planning::Waypoint>& path) {
  PathCheck c;
  if (path.empty()) return c;
  if (!s.voxels) {
    // The tests' brute-force distances (independent_checker.hpp), 1 cm sampling. Per segment only
    // the obstacles whose bounding box, from the shape definitions here, comes within `cap` of the
    // segment's box are measured (10,000 obstacles x 10,000 samples would take seconds a path);
    // the clearance reported is therefore min(true clearance, cap).
    const double cap = s.safety_radius + 2.0;
    std::vector<const Obstacle*> near;
    c.min_clearance = cap;
    bool in_bounds = true;
    auto box_of = [](const Obstacle& o, Vec3& lo, Vec3& hi) {
      switch (o.shape) {
        case Shape::Sphere: lo = o.p_W.array() - o.radius; hi = o.p_W.array() + o.radius; break;
        case Shape::Column:
          lo = Vec3(o.p_W.x() - o.radius, o.p_W.y() - o.radius, o.p_W.z());
          hi = Vec3(o.p_W.x() + o.radius, o.p_W.y() + o.radius, o.p_W.z() + o.height);
          break;
        case Shape::Box: lo = o.p_W - o.half_extents; hi = o.p_W + o.half_extents; break;
      }
    };
    auto visit = [&](const Vec3& p) {
      if (!s.bounds.contains(p)) in_bounds = false;
      for (const Obstacle* o : near) c.min_clearance = std::min(c.min_clearance, gapf::testing::bruteDistance(*o, p));
    };
    for (size_t i = 0; i < path.size(); ++i) {
      const Vec3 a = path[i == 0 ? 0 : i - 1].p_W, b = path[i].p_W;
      const Vec3 seg_lo = a.cwiseMin(b).array() - cap, seg_hi = a.cwiseMax(b).array() + cap;
      near.clear();
      for (const Obstacle& o : s.obstacles) {
        Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
        box_of(o, lo, hi);
        if ((lo.array() <= seg_hi.array()).all() && (hi.array() >= seg_lo.array()).all()) near.push_back(&o);
      }
      if (i == 0) {
        visit(a);
        continue;
      }
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
      for (int k = 1; k <= n; ++k) visit(a + (b - a) * (double(k) / n));
    }
    c.ok = in_bounds && c.min_clearance >= s.safety_radius - 1e-6;
    return c;
  }
  const double range = 4.0 * s.safety_radius + 1.0;
  c.min_clearance = std::numeric_limits<double>::infinity();
  bool in_bounds = true;
  auto visit = [&](const Vec3& p) {
    if (!s.bounds.contains(p)) in_bounds = false;
    c.min_clearance = std::min(c.min_clearance, s.voxels->clearance(p, range));
  };
  visit(path.front().p_W);
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec3 a = path[i - 1].p_W, b = path[i].p_W;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    for (int k = 1; k <= n; ++k) visit(a + (b - a) * (double(k) / n));
  }
  c.ok = in_bounds && c.min_clearance >= s.safety_radius - 1e-6;
  return c;
}

}  // namespace gapf::bench
