#pragma once
// The generated voxel worlds' grid, their portable random draws and the A* that gives each
// problem its optimal 26-connected length (README.md "Generated voxel worlds"). Shared by the
// maze, the forest and the halls, and by the tests (tests/bench).
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace gapf::bench {

// A dense occupancy grid, 1 byte a voxel, x fastest; out of bounds counts as blocked.
struct VoxelGrid {
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> blocked;

  VoxelGrid() = default;
  explicit VoxelGrid(const Eigen::Vector3i& s) : size(s), blocked(static_cast<std::size_t>(s.prod()), 0) {}
  bool inside(int x, int y, int z) const { return x >= 0 && y >= 0 && z >= 0 && x < size.x() && y < size.y() && z < size.z(); }
  std::size_t at(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size.x()) + static_cast<std::size_t>(x);
  }
  bool isBlocked(int x, int y, int z) const { return !inside(x, y, z) || blocked[at(x, y, z)]; }
  void set(int x, int y, int z, bool b) {
    if (inside(x, y, z)) blocked[at(x, y, z)] = b ? 1 : 0;
  }
  // Sets the box [lo, hi] (inclusive, clipped to the grid).
  void fill(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, bool b) {
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) set(x, y, z, b);
  }
  // Moving AI .3dmap text ("voxel X Y Z", then one "x y z" line per blocked voxel, x fastest
  // first): what a generated map is, byte for byte.
  std::string toMovingAiText() const;
};

// Portable draws: std::uniform_int_distribution is implementation-defined, these are not.
struct Draw {
  std::mt19937_64 engine;
  explicit Draw(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  int below(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }
  int between(int lo, int hi) { return lo + below(hi - lo + 1); }  // inclusive
};

// Optimal 26-connected grid length from s to t (steps 1, sqrt 2, sqrt 3; Moving AI's rule: a move
// is allowed only if every voxel of the box it spans is free, so no corner or edge is cut), by A*
// with the 3D octile heuristic. -1 if t is unreachable (or either end is blocked).
double astarLength(const VoxelGrid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& t);

// The generators (seeded: the same seed gives the same grid, byte for byte).
VoxelGrid makeMazeGrid(std::uint64_t seed);    // rooms and doors, 33 x 33 x 13
VoxelGrid makeForestGrid(std::uint64_t seed);  // trunks and canopies, 40 x 40 x 12

// Halls and doors (README.md "Generated voxel worlds"): storeys of open halls (pillars in the
// large ones) split by walls with narrow doors and by low corridors, the storeys joined by shafts
// through the floor slabs. Every free voxel is reachable from every other.
struct HallsConfig {
  Eigen::Vector3i size{200, 200, 36};
  // Storey k spans z in [k h, (k + 1) h): a 1-voxel floor slab at z = k h (none on the ground) and
  // free space above it up to the next slab or the top of the grid.
  int storey_height = 12;
  int min_hall = 40;       // smallest hall side [voxels]
  int max_hall = 110;      // halls longer than this are always split
  double corridor_probability = 0.35;  // a split becomes a corridor between two walls
  int corridor_width = 4, corridor_height = 6;
  int door_width = 4, door_height = 5;
  int pillar_spacing = 9;  // 2 x 2 pillars on this grid in halls at least 2 spacings across
  int shafts_per_slab = 6;
  int shaft_min = 8, shaft_max = 16;  // shaft footprint side [voxels]
};
VoxelGrid makeHallsGrid(std::uint64_t seed, const HallsConfig& cfg = {});

// "maze", "forest" or "halls" (default configuration); std::invalid_argument otherwise.
VoxelGrid makeVoxelGrid(const std::string& kind, std::uint64_t seed);

// Seeded problems: free voxel pairs at least half the grid's diagonal apart that the A* connects,
// up to `problems` of them (10,000 draws at most), with their optimal lengths.
struct VoxelProblem {
  Eigen::Vector3i start, goal;
  double optimal = 0.0;
};
std::vector<VoxelProblem> pickVoxelProblems(const VoxelGrid& g, std::size_t problems, std::uint64_t seed);

}  // namespace gapf::bench
