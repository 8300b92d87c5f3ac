#include "gapf/planning/voxel_world.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/planning/movingai.hpp"

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace gapf::planning {
namespace fs = std::filesystem;

namespace {

constexpr int kKeyOffset = 32768;  // OctoMap: key = floor(x / resolution) + 2^15, 16 bit
constexpr double kSqrt3 = 1.7320508075688772;
constexpr int kBlock = 8;  // cells per block edge of the coarse occupancy level
constexpr double kInf = std::numeric_limits<double>::infinity();

// Distance from p to the interval [lo, hi] on one axis.
inline double axisGap(double p, double lo, double hi) { return p < lo ? lo - p : (p > hi ? p - hi : 0.0); }

struct Attr {
  ObstacleClass cls = ObstacleClass::Building;
  double confidence = 1.0;
  double rho = 1.0;  // Eq. 7
};

void requireFinite(double v, const char* field) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string("VoxelWorldConfig.") + field + " must be finite");
}

}  // namespace

void VoxelWorldConfig::validate() const {
  requireFinite(resolution, "resolution");
  if (resolution <= 0.0) throw std::invalid_argument("VoxelWorldConfig.resolution must be positive");
  if (std::isnan(max_distance) || max_distance <= 0.0)
    throw std::invalid_argument("VoxelWorldConfig.max_distance must be positive");
  requireFinite(default_confidence, "default_confidence");
  if (default_confidence <= 0.0 || default_confidence > 1.0)
    throw std::invalid_argument("VoxelWorldConfig.default_confidence must be in (0, 1]");
  if (max_cells == 0) throw std::invalid_argument("VoxelWorldConfig.max_cells must be positive");
}

struct VoxelWorld::Impl {
  VoxelWorldConfig cfg;
  double res = 1.0;
  double inv = 1.0;
  Aabb box;
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();  // global voxel index of local cell (0, 0, 0)
  Eigen::Vector3i n = Eigen::Vector3i::Zero();   // grid size in cells
  Eigen::Vector3i nb = Eigen::Vector3i::Zero();  // grid size in blocks
  std::vector<std::uint16_t> cells;   // 0 = free, k = palette[k - 1]
  std::vector<std::uint16_t> blocks;  // occupied cells per kBlock^3 block
  std::vector<Attr> palette;
  std::size_t occupied = 0;
  double max_rho = 0.0;
  double horizon = 0.0;
  double edt_range = 0.0;
  std::unique_ptr<octomap::OcTree> tree;
  // Built by finish(), or on the first distance query with eager_distance_field off
  // (std::call_once keeps the const queries thread-safe).
  mutable std::once_flag edt_once;
  mutable std::unique_ptr<DynamicEDTOctomap> edt;

  void buildEdt() const {
    if (occupied == 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    const Vec3 cmin = centreOf(Eigen::Vector3i::Zero());
    const Vec3 cmax = centreOf(n - Eigen::Vector3i::Ones());
    edt = std::make_unique<DynamicEDTOctomap>(
        static_cast<float>(edt_range), tree.get(),
        octomap::point3d(static_cast<float>(cmin.x()), static_cast<float>(cmin.y()), static_cast<float>(cmin.z())),
        octomap::point3d(static_cast<float>(cmax.x()), static_cast<float>(cmax.y()), static_cast<float>(cmax.z())),
        false);
    edt->update(true);
    log::info("voxel world: EDT of {} x {} x {} cells in {:.2f} s", n.x(), n.y(), n.z(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const DynamicEDTOctomap* distanceField() const {
    std::call_once(edt_once, [this] { buildEdt(); });
    return edt.get();
  }

  // ---- indexing -------------------------------------------------------------------------------
  std::size_t linear(int x, int y, int z) const {
    return (static_cast<std::size_t>(x) * static_cast<std::size_t>(n.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(n.z()) +
           static_cast<std::size_t>(z);
  }
  std::size_t blockLinear(int x, int y, int z) const {
    return (static_cast<std::size_t>(x) * static_cast<std::size_t>(nb.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(nb.z()) +
           static_cast<std::size_t>(z);
  }
  bool inGrid(const Eigen::Vector3i& l) const { return (l.array() >= 0).all() && (l.array() < n.array()).all(); }
  std::uint16_t cellAt(const Eigen::Vector3i& l) const { return inGrid(l) ? cells[linear(l.x(), l.y(), l.z())] : 0; }
  Eigen::Vector3i globalIndex(const Vec3& p) const {
    // Clamped to int range first so that absurd queries cannot overflow the conversion.
    auto f = [&](double v) {
      return static_cast<int>(std::clamp(std::floor(v * inv), -1.0e9, 1.0e9));
    };
    return {f(p.x()), f(p.y()), f(p.z())};
  }
  Eigen::Vector3i localIndex(const Vec3& p) const { return globalIndex(p) - lo; }
  double cellMin(int axis, int local) const { return static_cast<double>(lo[axis] + local) * res; }
  double gap(const Vec3& p, int axis, int local) const {
    return axisGap(p[axis], cellMin(axis, local), cellMin(axis, local + 1));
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
  Vec3 centreOf(const Eigen::Vector3i& l) const {
    return ((lo + l).cast<double>().array() + 0.5) * res;
  }

  // ---- the EDT ---------------------------------------------------------------------------------
  enum class EdtState { Candidate, Nothing, Unknown };
  struct EdtHit {
    EdtState state = EdtState::Unknown;
    double centre_distance = 0.0;  // [m] EDT value at the cell centre
    Eigen::Vector3i obstacle = Eigen::Vector3i::Zero();  // local index of its closest occupied cell
  };
  // DynamicEDTOctomap::getDistanceAndClosestObstacle is const and only reads its distance array.
  EdtHit edtAt(const Eigen::Vector3i& local_cell) const {
    EdtHit h;
    const DynamicEDTOctomap* field = distanceField();
    if (!field) return h;
    const Vec3 c = centreOf(local_cell);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    octomap::point3d obstacle(nan, nan, nan);
    float d = -1.0f;
    field->getDistanceAndClosestObstacle(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                                        static_cast<float>(c.z())),
                                       d, obstacle);
    if (d < 0.0f) return h;  // outside the EDT's box (cannot happen for grid cells)
    h.centre_distance = d;
    if (std::isnan(obstacle.x())) {
      // No obstacle within the EDT's range of this cell centre.
      h.state = EdtState::Nothing;
      return h;
    }
    h.obstacle = localIndex(Vec3(obstacle.x(), obstacle.y(), obstacle.z()));
    h.state = cellAt(h.obstacle) != 0 ? EdtState::Candidate : EdtState::Unknown;
    return h;
  }
  // A lower bound on the surface distance from any point of the cell (documented in
  // README-voxel.md): the EDT's centre-to-centre distance minus the cell's and the voxel's
  // half-diagonals, minus one more voxel for the EDT's own propagation error.
  double edtLowerBound(const EdtHit& h) const {
    switch (h.state) {
      case EdtState::Nothing: return horizon;
      case EdtState::Candidate: return std::max(0.0, h.centre_distance - (kSqrt3 + 1.0) * res);
      case EdtState::Unknown: return 0.0;
    }
    return 0.0;
  }

  // ---- exact searches over the voxel cubes -------------------------------------------------------
  struct Best {
    double d2 = kInf;
    Eigen::Vector3i local = Eigen::Vector3i::Zero();
    bool found = false;
  };

  // Lowers `best` to the nearest occupied cube within sqrt(best.d2) of p (ties keep the earlier).
  // With stop_at_first it returns as soon as any cube within that distance is found.
  void scanOccupied(const Vec3& p, Best& best, bool stop_at_first) const {
    if (!(best.d2 < kInf)) return;
    const double w = std::sqrt(best.d2);
    const Eigen::Vector3i a = localIndex(p - Vec3::Constant(w)).cwiseMax(0);
    const Eigen::Vector3i b = localIndex(p + Vec3::Constant(w)).cwiseMin(n - Eigen::Vector3i::Ones());
    if ((a.array() > b.array()).any()) return;
    const Eigen::Vector3i ba = a / kBlock;
    const Eigen::Vector3i bb = b / kBlock;
    for (int bx = ba.x(); bx <= bb.x(); ++bx) {
      const int x0 = bx * kBlock, x1 = std::min(x0 + kBlock, n.x());
      const double gx = axisGap(p.x(), cellMin(0, x0), cellMin(0, x1));
      if (gx * gx > best.d2) continue;
      for (int by = ba.y(); by <= bb.y(); ++by) {
        const int y0 = by * kBlock, y1 = std::min(y0 + kBlock, n.y());
        const double gy = axisGap(p.y(), cellMin(1, y0), cellMin(1, y1));
        if (gx * gx + gy * gy > best.d2) continue;
        for (int bz = ba.z(); bz <= bb.z(); ++bz) {
          if (blocks[blockLinear(bx, by, bz)] == 0) continue;
          const int z0 = bz * kBlock, z1 = std::min(z0 + kBlock, n.z());
          const double gz = axisGap(p.z(), cellMin(2, z0), cellMin(2, z1));
          if (gx * gx + gy * gy + gz * gz > best.d2) continue;
          for (int x = std::max(x0, a.x()); x < x1 && x <= b.x(); ++x) {
            const double dx = gap(p, 0, x);
            const double dx2 = dx * dx;
            if (dx2 > best.d2) continue;
            for (int y = std::max(y0, a.y()); y < y1 && y <= b.y(); ++y) {
              const double dy = gap(p, 1, y);
              const double dxy2 = dx2 + dy * dy;
              if (dxy2 > best.d2) continue;
              const std::size_t base = linear(x, y, 0);
              for (int z = std::max(z0, a.z()); z < z1 && z <= b.z(); ++z) {
                if (cells[base + static_cast<std::size_t>(z)] == 0) continue;
                const double dz = gap(p, 2, z);
                const double d2 = dxy2 + dz * dz;
                if (d2 < best.d2 || (!best.found && d2 <= best.d2)) {
                  best.d2 = d2;
                  best.local = Eigen::Vector3i(x, y, z);
                  best.found = true;
                  if (stop_at_first) return;
                }
              }
            }
          }
        }
      }
    }
  }

  // Nearest occupied cube whose distance is <= limit (limit capped at the horizon). The EDT's
  // candidate only shrinks the exact search window.
  Best nearestOccupied(const Vec3& p, double limit) const {
    Best best;
    if (occupied == 0 || !(limit >= 0.0)) return best;
    limit = std::min(limit, horizon);
    const Eigen::Vector3i c = localIndex(p);
    const bool p_in_grid = inGrid(c);
    const EdtHit h = edtAt(c.cwiseMax(0).cwiseMin(n - Eigen::Vector3i::Ones()));
    if (h.state == EdtState::Nothing && p_in_grid) return best;  // beyond the horizon
    if (p_in_grid && edtLowerBound(h) > limit) return best;
    best.d2 = limit * limit;
    if (h.state == EdtState::Candidate) {
      const double e2 = cubeDistance2(p, h.obstacle);
      if (e2 <= best.d2) {
        best.d2 = e2;
        best.local = h.obstacle;
        best.found = true;
      }
    }
    scanOccupied(p, best, false);
    return best;
  }

  // Distance from p (inside the occupied union) to the nearest free space: free cells and the
  // outside of the grid. Capped at the horizon; exit point returned through `exit`.
  double freeDepth(const Vec3& p, Vec3& exit) const {
    // Outside of the grid box: free.
    double best = kInf;
    for (int a = 0; a < 3; ++a) {
      const double lo_d = p[a] - cellMin(a, 0), hi_d = cellMin(a, n[a]) - p[a];
      if (lo_d < best) {
        best = lo_d;
        exit = p;
        exit[a] = cellMin(a, 0);
      }
      if (hi_d < best) {
        best = hi_d;
        exit = p;
        exit[a] = cellMin(a, n[a]);
      }
    }
    best = std::max(best, 0.0);
    double w = res;
    for (;;) {
      const double window = std::min({w, horizon, best});
      double best2 = window * window;
      bool found = false;
      Eigen::Vector3i found_l = Eigen::Vector3i::Zero();
      const Eigen::Vector3i a = localIndex(p - Vec3::Constant(window)).cwiseMax(0);
      const Eigen::Vector3i b = localIndex(p + Vec3::Constant(window)).cwiseMin(n - Eigen::Vector3i::Ones());
      for (int x = a.x(); x <= b.x(); ++x) {
        const double dx = gap(p, 0, x);
        if (dx * dx > best2) continue;
        for (int y = a.y(); y <= b.y(); ++y) {
          const double dy = gap(p, 1, y);
          if (dx * dx + dy * dy > best2) continue;
          const std::size_t base = linear(x, y, 0);
          for (int z = a.z(); z <= b.z(); ++z) {
            if (cells[base + static_cast<std::size_t>(z)] != 0) continue;
            const double dz = gap(p, 2, z);
            const double d2 = dx * dx + dy * dy + dz * dz;
            if (d2 <= best2) {
              best2 = d2;
              found = true;
              found_l = Eigen::Vector3i(x, y, z);
            }
          }
        }
      }
      if (found) {
        exit = closestOnCube(p, found_l);
        return std::sqrt(best2);
      }
      if (best <= window) return best;  // the grid's outside is nearest
      if (window >= horizon) {
        exit = p;
        return horizon;
      }
      w *= 2.0;
    }
  }

  std::optional<NearObstacle> nearest(const Vec3& p, double range) const {
    const Best b = nearestOccupied(p, range);
    if (!b.found) return std::nullopt;
    NearObstacle o;
    o.index = static_cast<int>(linear(b.local.x(), b.local.y(), b.local.z()));
    const Attr& attr = palette[cells[static_cast<std::size_t>(o.index)] - 1u];
    o.cls = attr.cls;
    o.threat_distance = attr.rho;
    const double d = std::sqrt(b.d2);
    if (d > 0.0) {
      o.distance = d;
      o.direction = (p - closestOnCube(p, b.local)) / d;
      return o;
    }
    // On or inside the occupied union: signed, minus the way out (SurfaceDistance's convention).
    Vec3 exit = p;
    const double depth = freeDepth(p, exit);
    o.distance = depth > 0.0 ? -depth : 0.0;
    const Vec3 out_dir = exit - p;
    if (depth > 0.0 && out_dir.norm() > 0.0) {
      o.direction = out_dir.normalized();
    } else {
      const Vec3 from_centre = p - centreOf(b.local);
      o.direction = from_centre.norm() > 0.0 ? Vec3(from_centre.normalized()) : Vec3(Vec3::UnitZ());
    }
    return o;
  }

  // Exact: is some occupied cube within `radius` (inclusive) of p?
  bool anyOccupiedWithin(const Vec3& p, double radius) const {
    Best best;
    best.d2 = radius * radius;
    scanOccupied(p, best, true);
    return best.found;
  }

  // Exact min(D(p), window) without the EDT (small windows only).
  double localDistance(const Vec3& p, double window) const {
    Best best;
    best.d2 = window * window;
    scanOccupied(p, best, false);
    return best.found ? std::sqrt(best.d2) : window;
  }

  std::uint16_t paletteIndex(const Attr& a, std::map<std::pair<int, double>, std::uint16_t>& lookup) {
    const auto key = std::make_pair(static_cast<int>(a.cls), a.confidence);
    const auto it = lookup.find(key);
    if (it != lookup.end()) return it->second;
    if (palette.size() >= 65535) throw std::invalid_argument("voxel world: more than 65535 distinct (class, confidence) pairs");
    palette.push_back(a);
    const auto k = static_cast<std::uint16_t>(palette.size());
    lookup.emplace(key, k);
    return k;
  }
};

namespace {

using Impl = VoxelWorld::Impl;

// Allocates the grid that covers `bounds` on the OctoMap lattice.
std::unique_ptr<Impl> makeGrid(const VoxelWorldConfig& cfg, const Aabb& bounds) {
  cfg.validate();
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(bounds.min[a]) || !std::isfinite(bounds.max[a]))
      throw std::invalid_argument("voxel world: bounds must be finite");
    if (!(bounds.max[a] > bounds.min[a])) throw std::invalid_argument("voxel world: bounds must have positive extent on every axis");
  }
  auto w = std::make_unique<Impl>();
  w->cfg = cfg;
  w->res = cfg.resolution;
  w->inv = 1.0 / cfg.resolution;
  w->box = bounds;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(bounds.min[a] * w->inv);
    const double hi = std::floor(bounds.max[a] * w->inv);  // the cell holding the max face, too
    if (lo < -kKeyOffset || hi > kKeyOffset - 1)
      throw std::invalid_argument("voxel world: bounds exceed OctoMap's key range (+-32768 voxels of " +
                                  fmt::format("{}", w->res) + " m)");
    w->lo[a] = static_cast<int>(lo);
    w->n[a] = static_cast<int>(hi - lo) + 1;
  }
  const double cells = static_cast<double>(w->n.x()) * w->n.y() * w->n.z();
  if (cells > static_cast<double>(cfg.max_cells))
    throw std::invalid_argument(fmt::format(
        "voxel world: a {} x {} x {} grid ({:.0f} cells, ~{:.0f} MB with the EDT) exceeds VoxelWorldConfig.max_cells = {}",
        w->n.x(), w->n.y(), w->n.z(), cells, cells * 26.0 / 1e6, cfg.max_cells));
  w->cells.assign(static_cast<std::size_t>(cells), 0);
  return w;
}

// Counts, threat distances, the OctoMap tree and the EDT, once the cells are filled.
VoxelWorld::Impl& finish(Impl& w) {
  const auto t0 = std::chrono::steady_clock::now();
  for (Attr& a : w.palette) a.rho = threatDistance(a.cls, a.confidence, w.cfg.threat);
  w.nb = (w.n.array() + kBlock - 1) / kBlock;
  w.blocks.assign(static_cast<std::size_t>(w.nb.x()) * w.nb.y() * w.nb.z(), 0);
  std::vector<char> used(w.palette.size() + 1, 0);
  w.tree = std::make_unique<octomap::OcTree>(w.res);
  w.occupied = 0;
  for (int x = 0; x < w.n.x(); ++x)
    for (int y = 0; y < w.n.y(); ++y)
      for (int z = 0; z < w.n.z(); ++z) {
        const std::uint16_t c = w.cells[w.linear(x, y, z)];
        if (c == 0) continue;
        ++w.occupied;
        used[c] = 1;
        ++w.blocks[w.blockLinear(x / kBlock, y / kBlock, z / kBlock)];
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(w.lo.x() + x + kKeyOffset),
                                     static_cast<octomap::key_type>(w.lo.y() + y + kKeyOffset),
                                     static_cast<octomap::key_type>(w.lo.z() + z + kKeyOffset));
        w.tree->updateNode(key, true, true);  // lazy: inner nodes once, below
      }
  w.tree->updateInnerOccupancy();
  w.tree->prune();
  w.max_rho = 0.0;
  for (std::size_t k = 0; k < w.palette.size(); ++k)
    if (used[k + 1]) w.max_rho = std::max(w.max_rho, w.palette[k].rho);
  // The horizon covers every threat zone, so repulsion never misses an obstacle (Eq. 7-8).
  w.horizon = std::max(w.cfg.max_distance, w.max_rho);
  // The EDT looks further than the horizon by a cell diagonal plus one voxel, so "no obstacle
  // within the EDT's range of this cell's centre" proves "nothing within the horizon of any
  // point of the cell" (README-voxel.md).
  w.edt_range = w.horizon + (kSqrt3 + 1.0) * w.res;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log::info("voxel world: {} x {} x {} cells of {} m, {} occupied, horizon {:.2f} m, tree in {:.2f} s",
            w.n.x(), w.n.y(), w.n.z(), w.res, w.occupied, w.horizon, secs);
  if (w.cfg.eager_distance_field) w.distanceField();
  return w;
}

bool cubeMeetsObstacle(const Obstacle& o, const Vec3& cmin, const Vec3& cmax) {
  // Interior overlap (strict), so a voxel that only touches an obstacle stays free; the closed
  // union of the occupied cubes still contains the obstacle.
  switch (o.shape) {
    case Shape::Sphere: {
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double g = axisGap(o.p_W[a], cmin[a], cmax[a]);
        d2 += g * g;
      }
      return d2 < o.radius * o.radius;
    }
    case Shape::Column: {
      if (!(o.p_W.z() < cmax.z() && o.p_W.z() + o.height > cmin.z())) return false;
      const double gx = axisGap(o.p_W.x(), cmin.x(), cmax.x());
      const double gy = axisGap(o.p_W.y(), cmin.y(), cmax.y());
      return gx * gx + gy * gy < o.radius * o.radius;
    }
    case Shape::Box:
      for (int a = 0; a < 3; ++a)
        if (!(o.p_W[a] - o.half_extents[a] < cmax[a] && o.p_W[a] + o.half_extents[a] > cmin[a])) return false;
      return true;
  }
  return false;
}

// ---- sidecar ----------------------------------------------------------------------------------

struct Sidecar {
  double resolution = 0.0;
  Aabb bounds;
  std::vector<Attr> palette;
  int default_entry = 0;  // palette index (0-based) of voxels not listed
  std::vector<std::pair<Eigen::Vector3i, int>> voxels;
};

Sidecar readSidecar(const fs::path& path) {
  const std::string text = gapf::readFile(path);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const std::string src = path.string();
  auto fail = [&](const std::string& what) -> void {
    throw std::invalid_argument(src + ":" + std::to_string(line_no) + ": " + what);
  };
  auto nextLine = [&](const char* expect) -> std::istringstream {
    if (!std::getline(in, line)) {
      ++line_no;
      fail(std::string("truncated, expected ") + expect);
    }
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return std::istringstream(line);
  };
  auto expectEnd = [&](std::istringstream& s) {
    std::string extra;
    if (s >> extra) fail("unexpected '" + extra + "'");
  };
  Sidecar sc;
  {
    auto s = nextLine("'gapf-voxel-classes 1'");
    std::string magic;
    int version = 0;
    if (!(s >> magic >> version) || magic != "gapf-voxel-classes") fail("expected 'gapf-voxel-classes 1'");
    if (version != 1) fail("unsupported sidecar version " + std::to_string(version));
  }
  {
    auto s = nextLine("'resolution R'");
    std::string k;
    if (!(s >> k >> sc.resolution) || k != "resolution" || !(sc.resolution > 0.0)) fail("expected 'resolution R' with R > 0");
    expectEnd(s);
  }
  {
    auto s = nextLine("'bounds minx miny minz maxx maxy maxz'");
    std::string k;
    if (!(s >> k >> sc.bounds.min.x() >> sc.bounds.min.y() >> sc.bounds.min.z() >> sc.bounds.max.x() >>
          sc.bounds.max.y() >> sc.bounds.max.z()) ||
        k != "bounds")
      fail("expected 'bounds minx miny minz maxx maxy maxz'");
    expectEnd(s);
  }
  int count = 0;
  {
    auto s = nextLine("'palette N'");
    std::string k;
    if (!(s >> k >> count) || k != "palette" || count < 1 || count > 65535) fail("expected 'palette N' with 1 <= N <= 65535");
    expectEnd(s);
  }
  for (int i = 0; i < count; ++i) {
    auto s = nextLine("'<class> <confidence>'");
    std::string cls;
    Attr a;
    if (!(s >> cls >> a.confidence)) fail("expected '<class> <confidence>'");
    const auto c = parseObstacleClass(cls);
    if (!c) fail("unknown class '" + cls + "'");
    if (!(a.confidence > 0.0 && a.confidence <= 1.0)) fail("confidence must be in (0, 1]");
    a.cls = *c;
    expectEnd(s);
    sc.palette.push_back(a);
  }
  {
    auto s = nextLine("'default K'");
    std::string k;
    if (!(s >> k >> sc.default_entry) || k != "default" || sc.default_entry < 0 || sc.default_entry >= count)
      fail("expected 'default K' with K a palette index");
    expectEnd(s);
  }
  int nvox = 0;
  {
    auto s = nextLine("'voxels M'");
    std::string k;
    if (!(s >> k >> nvox) || k != "voxels" || nvox < 0) fail("expected 'voxels M'");
    expectEnd(s);
  }
  sc.voxels.reserve(static_cast<std::size_t>(nvox));
  for (int i = 0; i < nvox; ++i) {
    auto s = nextLine("'i j k palette_index'");
    Eigen::Vector3i v;
    int p = 0;
    if (!(s >> v.x() >> v.y() >> v.z() >> p)) fail("expected 'i j k palette_index'");
    if (p < 0 || p >= count) fail("palette index " + std::to_string(p) + " out of range");
    expectEnd(s);
    sc.voxels.emplace_back(v, p);
  }
  return sc;
}

}  // namespace

// ---- construction -----------------------------------------------------------------------------

VoxelWorld::VoxelWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VoxelWorld::VoxelWorld(VoxelWorld&&) noexcept = default;
VoxelWorld& VoxelWorld::operator=(VoxelWorld&&) noexcept = default;
VoxelWorld::~VoxelWorld() = default;

VoxelWorld VoxelWorld::fromVoxels(const std::vector<Eigen::Vector3i>& occupied, const Aabb& bounds,
                                  const VoxelWorldConfig& config) {
  auto w = makeGrid(config, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  const std::uint16_t k = w->paletteIndex({config.default_class, config.default_confidence, 0.0}, lookup);
  for (const Eigen::Vector3i& v : occupied) {
    const Eigen::Vector3i l = v - w->lo;
    if (!w->inGrid(l))
      throw std::invalid_argument(fmt::format("voxel world: voxel ({}, {}, {}) lies outside the bounds' grid", v.x(),
                                              v.y(), v.z()));
    w->cells[w->linear(l.x(), l.y(), l.z())] = k;
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

VoxelWorld VoxelWorld::fromMovingAiMap(const MovingAiMap& map, const VoxelWorldConfig& config) {
  config.validate();
  const Aabb bounds{Vec3::Zero(), map.size.cast<double>() * config.resolution};
  return fromVoxels(map.blocked, bounds, config);
}

VoxelWorld VoxelWorld::fromMovingAi(const fs::path& map3d, const VoxelWorldConfig& config) {
  return fromMovingAiMap(loadMovingAiMap(map3d), config);
}

VoxelWorld VoxelWorld::fromObstacles(const std::vector<Obstacle>& obstacles, const Aabb& bounds,
                                     const VoxelWorldConfig& config) {
  auto w = makeGrid(config, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    try {
      validate(o);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("obstacle " + std::to_string(i) + (o.id.empty() ? "" : " (" + o.id + ")") + ": " + e.what());
    }
    const std::uint16_t k = w->paletteIndex({o.cls, o.confidence, threatDistance(o.cls, o.confidence, config.threat)}, lookup);
    const double rho = w->palette[k - 1u].rho;
    const Aabb ob = o.bounds();
    const Eigen::Vector3i a = w->localIndex(ob.min).cwiseMax(0);
    const Eigen::Vector3i b = w->localIndex(ob.max).cwiseMin(w->n - Eigen::Vector3i::Ones());
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) {
          const Vec3 cmin(w->cellMin(0, x), w->cellMin(1, y), w->cellMin(2, z));
          const Vec3 cmax(w->cellMin(0, x + 1), w->cellMin(1, y + 1), w->cellMin(2, z + 1));
          if (!cubeMeetsObstacle(o, cmin, cmax)) continue;
          std::uint16_t& c = w->cells[w->linear(x, y, z)];
          // Overlaps keep the most cautious obstacle: the largest threat distance.
          if (c == 0 || w->palette[c - 1u].rho < rho) c = k;
        }
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

VoxelWorld VoxelWorld::fromBt(const fs::path& bt, const VoxelWorldConfig& config) {
  config.validate();
  std::error_code ec;
  if (!fs::exists(bt, ec)) throw std::runtime_error("OctoMap file " + bt.string() + " does not exist");
  octomap::OcTree tree(config.resolution);
  if (!tree.readBinary(bt.string()))
    throw std::runtime_error("cannot read " + bt.string() + " as an OctoMap binary tree (.bt)");
  VoxelWorldConfig cfg = config;
  cfg.resolution = tree.getResolution();

  std::vector<Eigen::Vector3i> voxels;
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int size = 1 << (depth - static_cast<int>(it.getDepth()));
    const octomap::OcTreeKey key = it.getIndexKey();
    for (int dx = 0; dx < size; ++dx)
      for (int dy = 0; dy < size; ++dy)
        for (int dz = 0; dz < size; ++dz)
          voxels.emplace_back(key[0] + dx - kKeyOffset, key[1] + dy - kKeyOffset, key[2] + dz - kKeyOffset);
  }

  const fs::path side = sidecarPath(bt);
  std::optional<Sidecar> sc;
  if (fs::exists(side, ec)) {
    sc = readSidecar(side);
    if (std::abs(sc->resolution - cfg.resolution) > 1e-9 * cfg.resolution)
      throw std::invalid_argument(side.string() + ": resolution " + fmt::format("{}", sc->resolution) +
                                  " does not match the tree's " + fmt::format("{}", cfg.resolution));
  }
  Aabb bounds;
  if (sc) {
    bounds = sc->bounds;
  } else {
    if (tree.size() == 0)
      throw std::invalid_argument(bt.string() + " holds an empty tree and has no sidecar: its bounds are unknown");
    tree.getMetricMin(bounds.min.x(), bounds.min.y(), bounds.min.z());
    tree.getMetricMax(bounds.max.x(), bounds.max.y(), bounds.max.z());
  }
  auto w = makeGrid(cfg, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  std::vector<std::uint16_t> entry;  // sidecar palette index -> ours
  std::uint16_t fill = 0;
  if (sc) {
    for (const Attr& a : sc->palette) entry.push_back(w->paletteIndex(a, lookup));
    fill = entry[static_cast<std::size_t>(sc->default_entry)];
  } else {
    fill = w->paletteIndex({cfg.default_class, cfg.default_confidence, 0.0}, lookup);
  }
  for (const Eigen::Vector3i& v : voxels) {
    const Eigen::Vector3i l = v - w->lo;
    if (!w->inGrid(l))
      throw std::invalid_argument(fmt::format("{}: occupied voxel ({}, {}, {}) lies outside the bounds", bt.string(),
                                              v.x(), v.y(), v.z()));
    w->cells[w->linear(l.x(), l.y(), l.z())] = fill;
  }
  if (sc) {
    for (const auto& [v, p] : sc->voxels) {
      const Eigen::Vector3i l = v - w->lo;
      if (w->cellAt(l) == 0)
        throw std::invalid_argument(fmt::format("{}: voxel ({}, {}, {}) is not occupied in {} (stale sidecar?)",
                                                side.string(), v.x(), v.y(), v.z(), bt.string()));
      w->cells[w->linear(l.x(), l.y(), l.z())] = entry[static_cast<std::size_t>(p)];
    }
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

fs::path VoxelWorld::sidecarPath(const fs::path& bt) { return fs::path(bt.string() + ".classes"); }

void VoxelWorld::saveBt(const fs::path& bt) const {
  const Impl& w = *impl_;
  writeFileAtomicallyVia(bt, [&](const fs::path& tmp) {
    // writeBinaryConst: the tree holds only occupied, pruned leaves, already at max likelihood.
    if (!w.tree->writeBinaryConst(tmp.string())) throw std::runtime_error("OctoMap could not write " + bt.string());
  });
  // Sidecar: the most common palette entry is the default; other voxels are listed.
  std::vector<std::size_t> uses(w.palette.size() + 1, 0);
  for (const std::uint16_t c : w.cells) ++uses[c];
  std::size_t def = 1;
  for (std::size_t k = 1; k < uses.size(); ++k)
    if (uses[k] > uses[def]) def = k;
  writeFileAtomically(sidecarPath(bt), [&](std::ostream& out) {
    out << "gapf-voxel-classes 1\n";
    out << fmt::format("resolution {}\n", w.res);
    out << fmt::format("bounds {} {} {} {} {} {}\n", w.box.min.x(), w.box.min.y(), w.box.min.z(), w.box.max.x(),
                       w.box.max.y(), w.box.max.z());
    out << "palette " << std::max<std::size_t>(w.palette.size(), 1) << "\n";
    if (w.palette.empty()) out << toString(w.cfg.default_class) << " " << fmt::format("{}", w.cfg.default_confidence) << "\n";
    for (const Attr& a : w.palette) out << toString(a.cls) << " " << fmt::format("{}", a.confidence) << "\n";
    out << "default " << (w.palette.empty() ? 0 : def - 1) << "\n";
    std::size_t listed = 0;
    for (std::size_t k = 1; k < uses.size(); ++k)
      if (k != def) listed += uses[k];
    out << "voxels " << listed << "\n";
    for (int x = 0; x < w.n.x(); ++x)
      for (int y = 0; y < w.n.y(); ++y)
        for (int z = 0; z < w.n.z(); ++z) {
          const std::uint16_t c = w.cells[w.linear(x, y, z)];
          if (c == 0 || c == def) continue;
          out << (w.lo.x() + x) << " " << (w.lo.y() + y) << " " << (w.lo.z() + z) << " " << (c - 1) << "\n";
        }
  });
}

// ---- queries ----------------------------------------------------------------------------------

Aabb VoxelWorld::bounds() const { return impl_->box; }

bool VoxelWorld::isFree(const Vec3& p_W, double radius) const {
  const Impl& w = *impl_;
  if (!w.box.contains(p_W)) return false;
  if (std::isnan(radius)) return false;
  if (w.occupied == 0) return true;
  if (radius < 0.0) return clearance(p_W) > radius;
  const Eigen::Vector3i c = w.localIndex(p_W);  // inside the grid: the grid covers the bounds
  const Impl::EdtHit h = w.edtAt(c);
  if (w.edtLowerBound(h) > radius) return true;
  if (h.state == Impl::EdtState::Candidate && w.cubeDistance2(p_W, h.obstacle) <= radius * radius) return false;
  return !w.anyOccupiedWithin(p_W, radius);
}

bool VoxelWorld::isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
  const Impl& w = *impl_;
  // The bounds are convex: both ends inside means the whole segment is.
  if (!w.box.contains(a_W) || !w.box.contains(b_W) || std::isnan(radius)) return false;
  if (w.occupied == 0) return true;
  const double length = (b_W - a_W).norm();
  if (!(length > 0.0)) return isFree(a_W, radius);
  if (radius < 0.0) radius = 0.0;  // a negative radius cannot make a segment "more" free
  const Vec3 dir = (b_W - a_W) / length;
  // Sphere tracing on the exact distance D (1-Lipschitz): every point closer than D(x) - radius
  // to x is free, so the walk skips that far. Far from obstacles the EDT's O(1) lower bound gives
  // the step; near them an exact local search does. A step below `margin` ends the walk
  // (conservative: some point of the segment is within radius + margin of a voxel).
  const double margin = w.res / 8.0;
  const double local_window = radius + w.res;
  double t = 0.0;
  for (;;) {
    const Vec3 x = a_W + t * dir;
    const double lb = w.edtLowerBound(w.edtAt(w.localIndex(x)));
    double step = lb - radius;
    if (step < w.res) {
      const double d = w.localDistance(x, local_window);
      if (d <= radius) return false;
      step = std::max(step, d - radius);
      if (step < margin) return false;
    }
    if (t + step > length) return true;
    t += step;
  }
}

double VoxelWorld::clearance(const Vec3& p_W) const {
  const auto o = impl_->nearest(p_W, impl_->horizon);
  return o ? o->distance : kInf;
}

void VoxelWorld::nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const {
  out.clear();
  if (!(range >= 0.0)) return;
  if (auto o = impl_->nearest(p_W, range)) out.push_back(*o);
}

std::optional<NearObstacle> VoxelWorld::nearestObstacle(const Vec3& p_W, double range) const {
  return impl_->nearest(p_W, range);
}

double VoxelWorld::maxThreatDistance() const { return impl_->max_rho; }
std::size_t VoxelWorld::occupiedVoxelCount() const { return impl_->occupied; }
double VoxelWorld::resolution() const { return impl_->res; }
double VoxelWorld::horizon() const { return impl_->horizon; }
const VoxelWorldConfig& VoxelWorld::config() const { return impl_->cfg; }
Eigen::Vector3i VoxelWorld::voxelIndex(const Vec3& p_W) const { return impl_->globalIndex(p_W); }
Vec3 VoxelWorld::voxelCentre(const Eigen::Vector3i& index) const {
  return (index.cast<double>().array() + 0.5) * impl_->res;
}
bool VoxelWorld::isOccupied(const Eigen::Vector3i& index) const { return impl_->cellAt(index - impl_->lo) != 0; }

std::optional<VoxelInfo> VoxelWorld::voxel(const Eigen::Vector3i& index) const {
  const std::uint16_t c = impl_->cellAt(index - impl_->lo);
  if (c == 0) return std::nullopt;
  const Attr& a = impl_->palette[c - 1u];
  return VoxelInfo{index, a.cls, a.confidence, a.rho};
}

std::optional<VoxelInfo> VoxelWorld::voxelAt(const Vec3& p_W) const { return voxel(voxelIndex(p_W)); }

std::vector<Eigen::Vector3i> VoxelWorld::occupiedVoxels() const {
  const Impl& w = *impl_;
  std::vector<Eigen::Vector3i> out;
  out.reserve(w.occupied);
  for (int x = 0; x < w.n.x(); ++x)
    for (int y = 0; y < w.n.y(); ++y)
      for (int z = 0; z < w.n.z(); ++z)
        if (w.cells[w.linear(x, y, z)] != 0) out.emplace_back(w.lo.x() + x, w.lo.y() + y, w.lo.z() + z);
  return out;
}

double VoxelWorld::edtDistance(const Vec3& p_W) const {
  const Impl& w = *impl_;
  const Eigen::Vector3i c = w.localIndex(p_W);
  if (!w.inGrid(c) || !w.distanceField()) return kInf;
  const Impl::EdtHit h = w.edtAt(c);
  return h.state == Impl::EdtState::Nothing ? kInf : h.centre_distance;
}

}  // namespace gapf::planning
