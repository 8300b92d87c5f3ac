// VoxelWorld's grid: the config check, sparse brick storage, the exact searches over the voxel
// cubes and the grid's construction and finishing (README-voxel.md "Storage", "Distances").
#include "voxel_world_impl.hpp"

#include "gapf/common/log.hpp"
#include "gapf/world/movingai.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace gapf::world {
namespace fs = std::filesystem;
using namespace voxel_detail;

namespace {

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
  if (std::isnan(single_field_cells) || single_field_cells < 0.0)
    throw std::invalid_argument("VoxelWorldConfig.single_field_cells must be >= 0");
  if (distance_cell_voxels != 0 && distance_cell_voxels != 1 && distance_cell_voxels != 2 &&
      distance_cell_voxels != 4 && distance_cell_voxels != 8)
    throw std::invalid_argument("VoxelWorldConfig.distance_cell_voxels must be 0 (auto), 1, 2, 4 or 8");
}

// ---- sparse storage ---------------------------------------------------------------------------

std::uint32_t& VoxelWorld::Impl::entryRef(int bx, int by, int bz) {
  std::int32_t& t = super_index[superLinear(bx >> 3, by >> 3, bz >> 3)];
  if (t < 0) {
    t = static_cast<std::int32_t>(tables.size() / kBrickCells);
    tables.resize(tables.size() + kBrickCells, 0u);
  }
  return tables[static_cast<std::size_t>(t) * kBrickCells + static_cast<std::size_t>(cellInBrick(bx, by, bz))];
}

std::uint32_t VoxelWorld::Impl::newSlot(std::uint16_t fill, bool uniform) {
  if (!uniform) {
    stored_cells += kBrickCells;
    if (stored_cells > cfg.max_cells)
      throw std::invalid_argument(fmt::format(
          "voxel world: more than VoxelWorldConfig.max_cells = {} stored voxel cells ({} bricks of {} m voxels that "
          "hold an obstacle surface)",
          cfg.max_cells, stored_cells / kBrickCells, res));
  }
  const std::size_t slot = slot_uniform.size();
  pool.resize(pool.size() + kBrickCells, fill);
  slot_uniform.push_back(uniform ? 1 : 0);
  return static_cast<std::uint32_t>(slot + 1);
}

std::uint32_t VoxelWorld::Impl::uniformSlot(std::uint16_t k) {
  if (uniform_of.size() <= k) uniform_of.resize(static_cast<std::size_t>(k) + 1, 0u);
  if (uniform_of[k] == 0) uniform_of[k] = newSlot(k, true);
  return uniform_of[k];
}

std::uint16_t* VoxelWorld::Impl::writableBrick(int bx, int by, int bz) {
  std::uint32_t e = entryRef(bx, by, bz);
  if (e == 0 || slot_uniform[e - 1]) {
    const std::uint16_t fill = e == 0 ? std::uint16_t{0} : pool[static_cast<std::size_t>(e - 1) * kBrickCells];
    e = newSlot(fill, false);
    entryRef(bx, by, bz) = e;
  }
  return pool.data() + static_cast<std::size_t>(e - 1) * kBrickCells;
}

void VoxelWorld::Impl::setCell(const Eigen::Vector3i& l, std::uint16_t k) {
  const Eigen::Vector3i q = l + shift;
  if (cellAt(l) == k) return;
  writableBrick(q.x() >> 3, q.y() >> 3, q.z() >> 3)[cellInBrick(q.x(), q.y(), q.z())] = k;
}

std::uint16_t VoxelWorld::Impl::paletteIndex(const Attr& a, std::map<std::pair<int, double>, std::uint16_t>& lookup) {
  const auto key = std::make_pair(static_cast<int>(a.cls), a.confidence);
  const auto it = lookup.find(key);
  if (it != lookup.end()) return it->second;
  if (palette.size() >= 65535) throw std::invalid_argument("voxel world: more than 65535 distinct (class, confidence) pairs");
  palette.push_back(a);
  const auto k = static_cast<std::uint16_t>(palette.size());
  lookup.emplace(key, k);
  return k;
}

// ---- exact searches over the voxel cubes -------------------------------------------------------

// Lowers `best` to the nearest occupied cube within sqrt(best.d2) of p (ties keep the earlier).
// With stop_at_first it returns as soon as any cube within that distance is found. Empty bricks
// are skipped whole.
void VoxelWorld::Impl::scanOccupied(const Vec3& p, Best& best, bool stop_at_first) const {
  if (!(best.d2 < kInf)) return;
  const double w = std::sqrt(best.d2);
  const Eigen::Vector3i a = localIndex(p - Vec3::Constant(w)).cwiseMax(0);
  const Eigen::Vector3i b = localIndex(p + Vec3::Constant(w)).cwiseMin(n - Eigen::Vector3i::Ones());
  if ((a.array() > b.array()).any()) return;
  const Eigen::Vector3i qa = a + shift, qb = b + shift;
  const Eigen::Vector3i ba = qa / kBrick, bb = qb / kBrick;
  const Eigen::Vector3i o = lo - shift;  // global index of storage cell 0
  auto qmin = [&](int axis, int q) { return static_cast<double>(o[axis] + q) * res; };
  for (int bx = ba.x(); bx <= bb.x(); ++bx) {
    const int x0 = bx * kBrick;
    const double gx = axisGap(p.x(), qmin(0, x0), qmin(0, x0 + kBrick));
    if (gx * gx > best.d2) continue;
    for (int by = ba.y(); by <= bb.y(); ++by) {
      const int y0 = by * kBrick;
      const double gy = axisGap(p.y(), qmin(1, y0), qmin(1, y0 + kBrick));
      if (gx * gx + gy * gy > best.d2) continue;
      for (int bz = ba.z(); bz <= bb.z(); ++bz) {
        const std::uint32_t e = brickEntry(bx, by, bz);
        if (e == 0) continue;
        const int z0 = bz * kBrick;
        const double gz = axisGap(p.z(), qmin(2, z0), qmin(2, z0 + kBrick));
        if (gx * gx + gy * gy + gz * gz > best.d2) continue;
        const std::uint16_t* cells = brickCells(e);
        for (int x = std::max(x0, qa.x()); x < x0 + kBrick && x <= qb.x(); ++x) {
          const double dx = axisGap(p.x(), qmin(0, x), qmin(0, x + 1));
          const double dx2 = dx * dx;
          if (dx2 > best.d2) continue;
          for (int y = std::max(y0, qa.y()); y < y0 + kBrick && y <= qb.y(); ++y) {
            const double dy = axisGap(p.y(), qmin(1, y), qmin(1, y + 1));
            const double dxy2 = dx2 + dy * dy;
            if (dxy2 > best.d2) continue;
            for (int z = std::max(z0, qa.z()); z < z0 + kBrick && z <= qb.z(); ++z) {
              if (cells[cellInBrick(x, y, z)] == 0) continue;
              const double dz = axisGap(p.z(), qmin(2, z), qmin(2, z + 1));
              const double d2 = dxy2 + dz * dz;
              if (d2 < best.d2 || (!best.found && d2 <= best.d2)) {
                best.d2 = d2;
                best.local = Eigen::Vector3i(x, y, z) - shift;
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

// Nearest occupied cube whose distance is <= limit (limit capped at the horizon). The field's
// candidate only shrinks the exact search window.
VoxelWorld::Impl::Best VoxelWorld::Impl::nearestOccupied(const Vec3& p, double limit) const {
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
    if (f == 1) {
      // The candidate is a voxel: its exact distance is an upper bound and a first answer.
      const Eigen::Vector3i v = h.obstacle - shift;
      const double e2 = cubeDistance2(p, v);
      if (cellAt(v) != 0 && e2 <= best.d2) {
        best.d2 = e2;
        best.local = v;
        best.found = true;
      }
    } else {
      // The candidate is a field cell holding an occupied voxel: its farthest point bounds D.
      best.d2 = std::min(best.d2, farthestOnFieldCell2(p, h.obstacle));
    }
  }
  scanOccupied(p, best, false);
  return best;
}

// Distance from p (inside the occupied union) to the nearest free space: free cells and the
// outside of the grid. Capped at the horizon; exit point returned through `exit`.
double VoxelWorld::Impl::freeDepth(const Vec3& p, Vec3& exit) const {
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
        for (int z = a.z(); z <= b.z(); ++z) {
          if (cellAt(Eigen::Vector3i(x, y, z)) != 0) continue;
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

std::optional<NearObstacle> VoxelWorld::Impl::nearest(const Vec3& p, double range) const {
  const Best b = nearestOccupied(p, range);
  if (!b.found) return std::nullopt;
  NearObstacle o;
  o.index = cellId(b.local);
  const Attr& attr = palette[cellAt(b.local) - 1u];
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

namespace voxel_detail {

// The sparse grid that covers `bounds` on the OctoMap lattice: only the super-block index is
// allocated here (a few bytes per 64^3 voxels); bricks come with the obstacles.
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
    // lo + kKeyOffset >= 0, so the remainder is the shift onto the brick lattice.
    w->shift[a] = (w->lo[a] + kKeyOffset) % kBrick;
    const int span = w->n[a] + w->shift[a];
    w->nsuper[a] = (span + kBrick * kSuper - 1) / (kBrick * kSuper);
  }
  const std::size_t supers = static_cast<std::size_t>(w->nsuper.x()) * w->nsuper.y() * w->nsuper.z();
  w->super_index.assign(supers, -1);
  return w;
}

// Compacts the bricks (a private brick whose cells all hold one value becomes the shared brick of
// that value, an all-free one disappears), counts, threat distances and the distance field.
Impl& finish(Impl& w) {
  const auto t0 = std::chrono::steady_clock::now();
  for (Attr& a : w.palette) a.rho = threatDistance(a.cls, a.confidence, w.cfg.threat);
  std::vector<std::uint16_t> pool;
  std::vector<char> uniform;
  std::vector<std::uint32_t> uniform_of(w.palette.size() + 1, 0u);
  std::vector<char> used(w.palette.size() + 1, 0);
  auto slotFor = [&](std::uint16_t k) {
    if (uniform_of[k] == 0) {
      pool.resize(pool.size() + kBrickCells, k);
      uniform.push_back(1);
      uniform_of[k] = static_cast<std::uint32_t>(uniform.size());
    }
    return uniform_of[k];
  };
  w.occupied = 0;
  w.stored_cells = 0;
  for (std::uint32_t& e : w.tables) {
    if (e == 0) continue;
    const std::uint16_t* cells = w.pool.data() + static_cast<std::size_t>(e - 1) * kBrickCells;
    if (w.slot_uniform[e - 1]) {
      w.occupied += kBrickCells;
      used[cells[0]] = 1;
      e = slotFor(cells[0]);
      continue;
    }
    std::size_t count = 0;
    bool same = true;
    for (int i = 0; i < kBrickCells; ++i) {
      if (cells[i] != 0) {
        ++count;
        used[cells[i]] = 1;
      }
      same = same && cells[i] == cells[0];
    }
    w.occupied += count;
    if (count == 0) {
      e = 0;
    } else if (same) {
      e = slotFor(cells[0]);
    } else {
      pool.insert(pool.end(), cells, cells + kBrickCells);
      uniform.push_back(0);
      w.stored_cells += kBrickCells;
      e = static_cast<std::uint32_t>(uniform.size());
    }
  }
  w.pool = std::move(pool);
  w.slot_uniform = std::move(uniform);
  w.uniform_of = std::move(uniform_of);
  w.max_rho = 0.0;
  for (std::size_t k = 0; k < w.palette.size(); ++k)
    if (used[k + 1]) w.max_rho = std::max(w.max_rho, w.palette[k].rho);
  // The horizon covers every threat zone, so repulsion never misses an obstacle (Eq. 7-8).
  w.horizon = std::max(w.cfg.max_distance, w.max_rho);
  w.setupField();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log::info("voxel world: {} x {} x {} voxels of {} m, {} occupied in {} bricks ({} stored), horizon {:.2f} m, "
            "distance field {} x {} x {} tiles of {} m cells, in {:.2f} s",
            w.n.x(), w.n.y(), w.n.z(), w.res, w.occupied, w.slot_uniform.size(), w.stored_cells / kBrickCells,
            w.horizon, w.ntiles.x(), w.ntiles.y(), w.ntiles.z(), w.R, secs);
  if (w.cfg.eager_distance_field && w.ntiles.prod() == 1) w.buildAllTiles();
  return w;
}

}  // namespace voxel_detail

}  // namespace gapf::world
