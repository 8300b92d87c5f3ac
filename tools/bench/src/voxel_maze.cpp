// Seeded 3D voxel mazes and forests in the Moving AI mould (README.md "Generated voxel worlds"),
// and the scenarios of every generated kind (halls: halls.cpp), each problem with its optimal
// 26-connected grid length from the A* of voxel_grid.cpp.
#include "bench.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/world/movingai.hpp"
#include "gapf/world/voxel_world.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace gapf::bench {

// Rooms with doors on stacked floors: walls every `room` voxels in x and y, one door (1 x 2
// voxels) per wall segment per storey, a narrow window (1 x 1) in some, and floor slabs every
// `storey` voxels with one 2 x 2 stairwell hole per room.
VoxelGrid makeMazeGrid(std::uint64_t seed) {
  Draw d(seed);
  VoxelGrid g(Eigen::Vector3i(33, 33, 13));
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
VoxelGrid makeForestGrid(std::uint64_t seed) {
  Draw d(seed);
  VoxelGrid g(Eigen::Vector3i(40, 40, 12));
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

VoxelGrid makeVoxelGrid(const std::string& kind, std::uint64_t seed) {
  if (kind == "maze") return makeMazeGrid(seed);
  if (kind == "forest") return makeForestGrid(seed);
  if (kind == "halls") return makeHallsGrid(seed);
  throw std::invalid_argument("voxel world kind must be maze, forest or halls, not '" + kind + "'");
}

std::vector<VoxelProblem> pickVoxelProblems(const VoxelGrid& g, std::size_t problems, std::uint64_t seed) {
  std::vector<VoxelProblem> out;
  Draw d(seed * 7919 + 17);
  // Problems: free voxel pairs at least half the diagonal apart that the A* connects.
  const double min_apart = 0.5 * Eigen::Vector3d(g.size.cast<double>()).norm();
  for (int attempt = 0; out.size() < problems && attempt < 10000; ++attempt) {
    const Eigen::Vector3i a(d.below(g.size.x()), d.below(g.size.y()), d.below(g.size.z()));
    const Eigen::Vector3i b(d.below(g.size.x()), d.below(g.size.y()), d.below(g.size.z()));
    if (g.isBlocked(a.x(), a.y(), a.z()) || g.isBlocked(b.x(), b.y(), b.z())) continue;
    if ((a - b).cast<double>().norm() < min_apart) continue;
    const double optimal = astarLength(g, a, b);
    if (optimal <= 0.0) continue;
    out.push_back({a, b, optimal});
  }
  return out;
}

namespace {

world::MovingAiMap toMap(const VoxelGrid& g) {
  world::MovingAiMap map;
  map.size = g.size;
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x)
        if (g.blocked[g.at(x, y, z)]) map.blocked.emplace_back(x, y, z);
  return map;
}

}  // namespace

std::vector<BenchScenario> makeVoxelMazeScenarios(const std::string& kind, std::size_t problems, std::uint64_t seed) {
  return makeVoxelGridScenarios(makeVoxelGrid(kind, seed), "voxel-" + kind, problems, seed);
}

std::vector<BenchScenario> makeVoxelGridScenarios(const VoxelGrid& g, const std::string& kind, std::size_t problems,
                                                  std::uint64_t seed) {
  const world::MovingAiMap map = toMap(g);
  world::VoxelWorldConfig cfg;
  cfg.resolution = 1.0;
  auto world = std::make_shared<world::VoxelWorld>(world::VoxelWorld::fromMovingAiMap(map, cfg));
  auto oracle = std::make_shared<VoxelOracle>(map.size, map.blocked, 1.0);
  std::vector<BenchScenario> out;
  for (const VoxelProblem& p : pickVoxelProblems(g, problems, seed)) {
    BenchScenario s;
    s.name = kind + "-" + std::to_string(seed) + "#" + std::to_string(out.size());
    s.kind = kind;
    s.world = world;
    s.voxels = oracle;
    s.bounds = world->bounds();
    s.start_W = world::voxelCentre(p.start, 1.0);
    s.goal_W = world::voxelCentre(p.goal, 1.0);
    s.safety_radius = 0.3;
    s.optimal_length = p.optimal;
    s.obstacle_count = map.blocked.size();
    out.push_back(std::move(s));
  }
  return out;
}

void writeVoxelMazeFiles(const std::string& kind, std::size_t problems, std::uint64_t seed, const std::filesystem::path& dir) {
  const VoxelGrid g = makeVoxelGrid(kind, seed);
  const std::string stem = "voxel-" + kind + "-" + std::to_string(seed);
  std::filesystem::create_directories(dir);
  writeFileAtomically(dir / (stem + ".3dmap"), g.toMovingAiText());
  std::string scen = "version 1\n" + stem + ".3dmap\n";
  char line[160];
  for (const VoxelProblem& p : pickVoxelProblems(g, problems, seed)) {
    const double straight = (p.goal - p.start).cast<double>().norm();
    std::snprintf(line, sizeof line, "%d %d %d %d %d %d %.6f %.6f\n", p.start.x(), p.start.y(),
                  p.start.z(), p.goal.x(), p.goal.y(), p.goal.z(), p.optimal, p.optimal / straight);
    scen += line;
  }
  writeFileAtomically(dir / (stem + ".3dscen"), scen);
}

}  // namespace gapf::bench
