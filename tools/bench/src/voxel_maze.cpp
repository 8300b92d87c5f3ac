// Seeded 3D voxel mazes and forests in the Moving AI mould (README.md "Generated voxel worlds"),
// with the optimal 26-connected grid length of each problem from an A* here.
#include "bench.hpp"

#include "gapf/world/movingai.hpp"
#include "gapf/world/voxel_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <stdexcept>

namespace gapf::bench {
namespace {

struct Grid {
  Eigen::Vector3i size;
  std::vector<std::uint8_t> blocked;
  bool inside(int x, int y, int z) const { return x >= 0 && y >= 0 && z >= 0 && x < size.x() && y < size.y() && z < size.z(); }
  std::size_t at(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size.x()) + static_cast<std::size_t>(x);
  }
  bool isBlocked(int x, int y, int z) const { return !inside(x, y, z) || blocked[at(x, y, z)]; }
  void set(int x, int y, int z, bool b) {
    if (inside(x, y, z)) blocked[at(x, y, z)] = b ? 1 : 0;
  }
};

// Portable draws (std::uniform_int_distribution is implementation-defined).
struct Draw {
  std::mt19937_64 engine;
  explicit Draw(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  int below(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }
};

// Rooms with doors on stacked floors: walls every `room` voxels in x and y, one door (1 x 2
// voxels) per wall segment per storey, a narrow window (1 x 1) in some, and floor slabs every
// `storey` voxels with one 2 x 2 stairwell hole per room.
Grid makeMaze(std::uint64_t seed) {
  Draw d(seed);
  Grid g{Eigen::Vector3i(33, 33, 13), {}};
  g.blocked.assign(static_cast<std::size_t>(g.size.prod()), 0);
  const int room = 8, storey = 6;
  for (int z = 0; z < g.size.z(); ++z) {
    for (int k = 0; k < g.size.x(); k += room)
      for (int y = 0; y < g.size.y(); ++y) g.set(k, y, z, true);
    for (int k = 0; k < g.size.y(); k += room)
      for (int x = 0; x < g.size.x(); ++x) g.set(x, k, z, true);
  }
  for (int z = storey; z < g.size.z(); z += storey)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) g.set(x, y, z, true);
  // Openings, per storey (floor level z0 + 1).
  for (int z0 = 0; z0 < g.size.z(); z0 += storey) {
    const int top = std::min(g.size.z() - 1, z0 + storey - 1);
    for (int w = room; w < g.size.x() - 1; w += room)
      for (int c = 0; c + room <= g.size.y() - 1; c += room) {
        const int door = c + 1 + d.below(room - 1);
        for (int z = z0 + 1; z <= std::min(top, z0 + 2); ++z) g.set(w, door, z, false);
        if (d.uniform() < 0.5) g.set(w, c + 1 + d.below(room - 1), std::min(top, z0 + 4), false);  // window
      }
    for (int w = room; w < g.size.y() - 1; w += room)
      for (int c = 0; c + room <= g.size.x() - 1; c += room) {
        const int door = c + 1 + d.below(room - 1);
        for (int z = z0 + 1; z <= std::min(top, z0 + 2); ++z) g.set(door, w, z, false);
        if (d.uniform() < 0.5) g.set(c + 1 + d.below(room - 1), w, std::min(top, z0 + 4), false);
      }
  }
  for (int z = storey; z < g.size.z(); z += storey)
    for (int ry = 0; ry + room <= g.size.y() - 1; ry += room)
      for (int rx = 0; rx + room <= g.size.x() - 1; rx += room) {
        const int hx = rx + 1 + d.below(room - 2), hy = ry + 1 + d.below(room - 2);
        for (int dx = 0; dx < 2; ++dx)
          for (int dy = 0; dy < 2; ++dy) g.set(hx + dx, hy + dy, z, false);
      }
  return g;
}

// A dense forest: 1 x 1 or 2 x 2 columns of random height over a 40 x 40 x 12 ground, 18% of the
// ground cells a trunk, with canopy blocks on some.
Grid makeForest(std::uint64_t seed) {
  Draw d(seed);
  Grid g{Eigen::Vector3i(40, 40, 12), {}};
  g.blocked.assign(static_cast<std::size_t>(g.size.prod()), 0);
  const int trunks = static_cast<int>(0.18 * g.size.x() * g.size.y() / 2.0);
  for (int t = 0; t < trunks; ++t) {
    const int x = d.below(g.size.x()), y = d.below(g.size.y());
    const int w = d.uniform() < 0.3 ? 2 : 1;
    const int h = 4 + d.below(g.size.z() - 4);
    for (int dx = 0; dx < w; ++dx)
      for (int dy = 0; dy < w; ++dy)
        for (int z = 0; z < h; ++z) g.set(x + dx, y + dy, z, true);
    if (d.uniform() < 0.3 && h >= 6)  // canopy
      for (int dx = -1; dx <= w; ++dx)
        for (int dy = -1; dy <= w; ++dy) g.set(x + dx, y + dy, h - 1, true);
  }
  return g;
}

// Optimal 26-connected grid length (steps 1, sqrt 2, sqrt 3; Moving AI's rule: a move is allowed
// only if every voxel of the box it spans is free, so no corner or edge is cut). -1 if unreachable.
double astar(const Grid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& t) {
  const std::size_t n = static_cast<std::size_t>(g.size.prod());
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> closed(n, 0);
  auto h = [&](int x, int y, int z) {
    // Octile distance in 3D: admissible and consistent for these step costs.
    int a[3] = {std::abs(x - t.x()), std::abs(y - t.y()), std::abs(z - t.z())};
    std::sort(a, a + 3);
    return (std::sqrt(3.0) - std::sqrt(2.0)) * a[0] + (std::sqrt(2.0) - 1.0) * a[1] + 1.0 * a[2];
  };
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  cost[g.at(s.x(), s.y(), s.z())] = 0.0;
  open.push({h(s.x(), s.y(), s.z()), g.at(s.x(), s.y(), s.z())});
  const std::size_t goal = g.at(t.x(), t.y(), t.z());
  const auto sx = static_cast<std::size_t>(g.size.x()), sy = static_cast<std::size_t>(g.size.y());
  while (!open.empty()) {
    const std::size_t cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == goal) return cost[cur];
    const int x = static_cast<int>(cur % sx), y = static_cast<int>((cur / sx) % sy), z = static_cast<int>(cur / (sx * sy));
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          bool ok = true;
          for (int ex = 0; ex <= std::abs(dx) && ok; ++ex)
            for (int ey = 0; ey <= std::abs(dy) && ok; ++ey)
              for (int ez = 0; ez <= std::abs(dz) && ok; ++ez)
                if ((ex || ey || ez) && g.isBlocked(x + ex * dx, y + ey * dy, z + ez * dz)) ok = false;
          if (!ok) continue;
          const std::size_t next = g.at(x + dx, y + dy, z + dz);
          const double c = cost[cur] + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (c < cost[next]) {
            cost[next] = c;
            open.push({c + h(x + dx, y + dy, z + dz), next});
          }
        }
  }
  return -1.0;
}

}  // namespace

std::vector<BenchScenario> makeVoxelMazeScenarios(const std::string& kind, std::size_t problems, std::uint64_t seed) {
  if (kind != "maze" && kind != "forest") throw std::invalid_argument("voxel world kind must be maze or forest");
  const Grid g = kind == "maze" ? makeMaze(seed) : makeForest(seed);
  world::MovingAiMap map;
  map.size = g.size;
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x)
        if (g.blocked[g.at(x, y, z)]) map.blocked.emplace_back(x, y, z);
  world::VoxelWorldConfig cfg;
  cfg.resolution = 1.0;
  auto world = std::make_shared<world::VoxelWorld>(world::VoxelWorld::fromMovingAiMap(map, cfg));
  auto oracle = std::make_shared<VoxelOracle>(map.size, map.blocked, 1.0);
  std::vector<BenchScenario> out;
  Draw d(seed * 7919 + 17);
  // Problems: free voxel pairs at least half the diagonal apart that the A* connects.
  const double min_apart = 0.5 * Eigen::Vector3d(g.size.cast<double>()).norm();
  for (int attempt = 0; out.size() < problems && attempt < 10000; ++attempt) {
    const Eigen::Vector3i a(d.below(g.size.x()), d.below(g.size.y()), d.below(g.size.z()));
    const Eigen::Vector3i b(d.below(g.size.x()), d.below(g.size.y()), d.below(g.size.z()));
    if (g.isBlocked(a.x(), a.y(), a.z()) || g.isBlocked(b.x(), b.y(), b.z())) continue;
    if ((a - b).cast<double>().norm() < min_apart) continue;
    const double optimal = astar(g, a, b);
    if (optimal <= 0.0) continue;
    BenchScenario s;
    s.name = "voxel-" + kind + "-" + std::to_string(seed) + "#" + std::to_string(out.size());
    s.kind = "voxel-" + kind;
    s.world = world;
    s.voxels = oracle;
    s.bounds = world->bounds();
    s.start_W = world::voxelCentre(a, 1.0);
    s.goal_W = world::voxelCentre(b, 1.0);
    s.safety_radius = 0.3;
    s.optimal_length = optimal;
    s.obstacle_count = map.blocked.size();
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace gapf::bench
