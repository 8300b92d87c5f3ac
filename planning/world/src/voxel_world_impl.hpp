#pragma once
// Internal to gapf::world: VoxelWorld's sparse voxel storage, its tiled distance field
// (DynamicEDT3D per tile, built on demand) and the exact searches. planning/README-voxel.md
// documents the layout and why.
#include "gapf/world/voxel_world.hpp"

#include <dynamicEDT3D/dynamicEDT3D.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace gapf::world {
namespace voxel_detail {

constexpr int kKeyOffset = 32768;  // OctoMap: key = floor(x / resolution) + 2^15, 16 bit
constexpr double kSqrt3 = 1.7320508075688772;
constexpr int kBrick = 8;          // voxels per brick edge: one OctoMap node three levels above the leaves
constexpr int kBrickCells = kBrick * kBrick * kBrick;
constexpr int kSuper = 8;          // bricks per super-block edge (the dense top-level index)
constexpr int kTileEdge = 16;      // distance-field cells per tile edge (tiled worlds)
constexpr double kInf = std::numeric_limits<double>::infinity();

// Distance from p to the interval [lo, hi] on one axis.
inline double axisGap(double p, double lo, double hi) { return p < lo ? lo - p : (p > hi ? p - hi : 0.0); }
inline int cellInBrick(int qx, int qy, int qz) { return ((qx & 7) * kBrick + (qy & 7)) * kBrick + (qz & 7); }

struct Attr {
  ObstacleClass cls = ObstacleClass::Building;
  double confidence = 1.0;
  double rho = 1.0;  // Eq. 7
};

}  // namespace voxel_detail

struct VoxelWorld::Impl {
  using Attr = voxel_detail::Attr;
  VoxelWorldConfig cfg;
  double res = 1.0;
  double inv = 1.0;
  Aabb box;
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();     // global voxel index of local cell (0, 0, 0)
  Eigen::Vector3i n = Eigen::Vector3i::Zero();      // grid size in voxels
  // Storage coordinates q = local + shift, so that bricks sit on the OctoMap lattice (lo - shift
  // is a multiple of kBrick) and a full brick is exactly one pruned OctoMap node.
  Eigen::Vector3i shift = Eigen::Vector3i::Zero();
  Eigen::Vector3i nsuper = Eigen::Vector3i::Zero();  // super blocks per axis
  std::vector<std::int32_t> super_index;  // per super block: -1 (no brick) or its brick table
  std::vector<std::uint32_t> tables;      // kSuper^3 entries per table: 0 = empty brick, else slot + 1
  std::vector<std::uint16_t> pool;        // kBrickCells cells per slot: 0 = free, k = palette[k - 1]
  std::vector<char> slot_uniform;         // per slot: a shared brick whose cells all hold one value
  std::vector<std::uint32_t> uniform_of;  // per palette value (index k): 0, or its shared slot + 1
  std::size_t stored_cells = 0;           // cells of private (mixed) bricks, for max_cells
  std::vector<Attr> palette;
  std::size_t occupied = 0;
  double max_rho = 0.0;
  double horizon = 0.0;
  double edt_range = 0.0;

  // ---- the distance field: DynamicEDT3D per tile, each built on its first query ----------------
  int f = 1;          // voxels per distance-field cell edge
  double R = 1.0;     // [m] distance-field cell edge
  Eigen::Vector3i cmin = Eigen::Vector3i::Zero();   // field-cell range covering the grid (storage coords / f)
  Eigen::Vector3i ncoarse = Eigen::Vector3i::Zero();
  Eigen::Vector3i tile_edge = Eigen::Vector3i::Zero();  // field cells per tile edge
  Eigen::Vector3i ntiles = Eigen::Vector3i::Zero();
  int pad = 0;        // field cells each tile's field reaches beyond the tile
  int maxdist_sq = 0; // DynamicEDT3D's horizon in squared field cells
  struct Tile {
    std::once_flag once;
    std::unique_ptr<DynamicEDT3D> edt;  // null: no occupied cell within the field's reach
    Eigen::Vector3i origin = Eigen::Vector3i::Zero();  // field cell of edt's (0, 0, 0)
    std::size_t cells = 0;
  };
  std::unique_ptr<Tile[]> tiles;
  mutable std::atomic<std::size_t> tiles_built{0};
  mutable std::atomic<std::size_t> field_cells{0};

  // ---- storage ---------------------------------------------------------------------------------
  std::size_t superLinear(int sx, int sy, int sz) const {
    return (static_cast<std::size_t>(sx) * static_cast<std::size_t>(nsuper.y()) + static_cast<std::size_t>(sy)) *
               static_cast<std::size_t>(nsuper.z()) +
           static_cast<std::size_t>(sz);
  }
  // Storage brick coordinates, which must lie in the storage range.
  std::uint32_t brickEntry(int bx, int by, int bz) const {
    const std::int32_t t = super_index[superLinear(bx >> 3, by >> 3, bz >> 3)];
    if (t < 0) return 0;
    return tables[static_cast<std::size_t>(t) * voxel_detail::kBrickCells +
                  static_cast<std::size_t>(voxel_detail::cellInBrick(bx, by, bz))];
  }
  const std::uint16_t* brickCells(std::uint32_t entry) const {
    return pool.data() + static_cast<std::size_t>(entry - 1u) * voxel_detail::kBrickCells;
  }
  bool inGrid(const Eigen::Vector3i& l) const { return (l.array() >= 0).all() && (l.array() < n.array()).all(); }
  std::uint16_t cellAt(const Eigen::Vector3i& l) const {
    if (!inGrid(l)) return 0;
    const Eigen::Vector3i q = l + shift;
    const std::uint32_t e = brickEntry(q.x() >> 3, q.y() >> 3, q.z() >> 3);
    return e == 0 ? std::uint16_t{0} : brickCells(e)[voxel_detail::cellInBrick(q.x(), q.y(), q.z())];
  }
  // A stable id for a local cell: its linear index in the grid (folded into int for huge grids).
  int cellId(const Eigen::Vector3i& l) const {
    const std::uint64_t lin =
        (static_cast<std::uint64_t>(l.x()) * static_cast<std::uint64_t>(n.y()) + static_cast<std::uint64_t>(l.y())) *
            static_cast<std::uint64_t>(n.z()) +
        static_cast<std::uint64_t>(l.z());
    if (lin <= 0x7fffffffull) return static_cast<int>(lin);
    return static_cast<int>((lin ^ (lin >> 31)) & 0x7fffffffull);
  }

  // Construction only.
  std::uint32_t& entryRef(int bx, int by, int bz);
  std::uint32_t newSlot(std::uint16_t fill, bool uniform);
  std::uint32_t uniformSlot(std::uint16_t k);
  std::uint16_t* writableBrick(int bx, int by, int bz);
  void setCell(const Eigen::Vector3i& l, std::uint16_t k);  // l in the grid
  void setBrickUniform(int bx, int by, int bz, std::uint16_t k) { entryRef(bx, by, bz) = uniformSlot(k); }
  bool brickInGrid(int bx, int by, int bz) const {
    const Eigen::Vector3i a = Eigen::Vector3i(bx, by, bz) * voxel_detail::kBrick - shift;
    return (a.array() >= 0).all() && ((a.array() + voxel_detail::kBrick) <= n.array()).all();
  }
  // Calls fn(bx, by, bz, entry) for every non-empty brick, in storage order.
  template <class Fn>
  void forEachBrick(Fn&& fn) const {
    for (int sx = 0; sx < nsuper.x(); ++sx)
      for (int sy = 0; sy < nsuper.y(); ++sy)
        for (int sz = 0; sz < nsuper.z(); ++sz) {
          const std::int32_t t = super_index[superLinear(sx, sy, sz)];
          if (t < 0) continue;
          for (int i = 0; i < voxel_detail::kSuper; ++i)
            for (int j = 0; j < voxel_detail::kSuper; ++j)
              for (int k = 0; k < voxel_detail::kSuper; ++k) {
                const int bx = sx * voxel_detail::kSuper + i, by = sy * voxel_detail::kSuper + j,
                          bz = sz * voxel_detail::kSuper + k;
                const std::uint32_t e = brickEntry(bx, by, bz);
                if (e != 0) fn(bx, by, bz, e);
              }
        }
  }

  // ---- indexing -------------------------------------------------------------------------------
  Eigen::Vector3i globalIndex(const Vec3& p) const {
    // Clamped to int range first so that absurd queries cannot overflow the conversion.
    auto fl = [&](double v) { return static_cast<int>(std::clamp(std::floor(v * inv), -1.0e9, 1.0e9)); };
    return {fl(p.x()), fl(p.y()), fl(p.z())};
  }
  Eigen::Vector3i localIndex(const Vec3& p) const { return globalIndex(p) - lo; }
  double cellMin(int axis, int local) const { return static_cast<double>(lo[axis] + local) * res; }
  double gap(const Vec3& p, int axis, int local) const {
    return voxel_detail::axisGap(p[axis], cellMin(axis, local), cellMin(axis, local + 1));
  }
  double cubeDistance2(const Vec3& p, const Eigen::Vector3i& l) const {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double g = gap(p, a, l[a]);
      d2 += g * g;
    }
    return d2;
  }
  Vec3 closestOnCube(const Vec3& p, const Eigen::Vector3i& l) const {
    Vec3 c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(p[a], cellMin(a, l[a]), cellMin(a, l[a] + 1));
    return c;
  }
  Vec3 centreOf(const Eigen::Vector3i& l) const { return ((lo + l).cast<double>().array() + 0.5) * res; }

  // ---- the distance field (voxel_world_distance.cpp) -------------------------------------------
  void setupField();
  void buildTile(Tile& t, const Eigen::Vector3i& ti) const;
  void buildAllTiles() const;
  enum class EdtState { Candidate, Nothing, Unknown };
  struct EdtHit {
    EdtState state = EdtState::Unknown;
    double centre_distance = 0.0;  // [m] field value at the field cell's centre
    Eigen::Vector3i obstacle = Eigen::Vector3i::Zero();  // its closest occupied field cell (storage coords / f)
  };
  EdtHit edtAt(const Eigen::Vector3i& local_cell) const;  // local_cell in the grid
  // A lower bound on the surface distance from any point of the field cell (README-voxel.md):
  // the centre-to-centre distance minus the two half-diagonals and one cell of DynamicEDT3D's
  // own propagation error.
  double edtLowerBound(const EdtHit& h) const {
    switch (h.state) {
      case EdtState::Nothing: return horizon;
      case EdtState::Candidate: return std::max(0.0, h.centre_distance - (voxel_detail::kSqrt3 + 1.0) * R);
      case EdtState::Unknown: return 0.0;
    }
    return 0.0;
  }
  // The field cell's cube [m], for the upper bound a Candidate gives.
  double farthestOnFieldCell2(const Vec3& p, const Eigen::Vector3i& c) const {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double lo_m = static_cast<double>(lo[a] - shift[a] + c[a] * f) * res;
      const double hi_m = lo_m + R;
      const double g = std::max(std::abs(p[a] - lo_m), std::abs(p[a] - hi_m));
      d2 += g * g;
    }
    return d2;
  }

  // ---- exact searches over the voxel cubes (voxel_world.cpp) ------------------------------------
  struct Best {
    double d2 = voxel_detail::kInf;
    Eigen::Vector3i local = Eigen::Vector3i::Zero();
    bool found = false;
  };
  void scanOccupied(const Vec3& p, Best& best, bool stop_at_first) const;
  Best nearestOccupied(const Vec3& p, double limit) const;
  double freeDepth(const Vec3& p, Vec3& exit) const;
  std::optional<NearObstacle> nearest(const Vec3& p, double range) const;
  bool anyOccupiedWithin(const Vec3& p, double radius) const {
    Best best;
    best.d2 = radius * radius;
    scanOccupied(p, best, true);
    return best.found;
  }
  double localDistance(const Vec3& p, double window) const {
    Best best;
    best.d2 = window * window;
    scanOccupied(p, best, false);
    return best.found ? std::sqrt(best.d2) : window;
  }

  std::uint16_t paletteIndex(const Attr& a, std::map<std::pair<int, double>, std::uint16_t>& lookup);
};

namespace voxel_detail {
using Impl = VoxelWorld::Impl;
std::unique_ptr<Impl> makeGrid(const VoxelWorldConfig& cfg, const Aabb& bounds);
Impl& finish(Impl& w);
}  // namespace voxel_detail

}  // namespace gapf::world
