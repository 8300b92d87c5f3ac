// VoxelWorld: sparse storage, rasterisation and the exact queries. The distance field is in
// voxel_world_distance.cpp, .bt and sidecar I/O in voxel_world_io.cpp (README-voxel.md).
#include "voxel_world_impl.hpp"

#include "gapf/common/log.hpp"
#include "gapf/planning/movingai.hpp"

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

namespace gapf::planning {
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

namespace {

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

// True when the cube lies inside the obstacle's closure, so that every voxel of the cube meets
// its interior (a whole brick can then be filled at once).
bool cubeInsideObstacle(const Obstacle& o, const Vec3& cmin, const Vec3& cmax) {
  auto far2 = [&](int a) {
    const double g = std::max(std::abs(o.p_W[a] - cmin[a]), std::abs(o.p_W[a] - cmax[a]));
    return g * g;
  };
  switch (o.shape) {
    case Shape::Sphere: return far2(0) + far2(1) + far2(2) < o.radius * o.radius;
    case Shape::Column:
      return cmin.z() >= o.p_W.z() && cmax.z() <= o.p_W.z() + o.height && far2(0) + far2(1) < o.radius * o.radius;
    case Shape::Box:
      for (int a = 0; a < 3; ++a)
        if (!(cmin[a] >= o.p_W[a] - o.half_extents[a] && cmax[a] <= o.p_W[a] + o.half_extents[a])) return false;
      return true;
  }
  return false;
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
    w->setCell(l, k);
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
  const Eigen::Vector3i o_q = w->lo - w->shift;  // global index of storage cell 0
  auto qmin = [&](int axis, int q) { return static_cast<double>(o_q[axis] + q) * w->res; };
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    try {
      validate(o);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("obstacle " + std::to_string(i) + (o.id.empty() ? "" : " (" + o.id + ")") + ": " + e.what());
    }
    const std::uint16_t k = w->paletteIndex({o.cls, o.confidence, threatDistance(o.cls, o.confidence, config.threat)}, lookup);
    const double rho = w->palette[k - 1u].rho;
    // Overlaps keep the most cautious obstacle: the largest threat distance.
    auto wins = [&](std::uint16_t c) { return c == 0 || w->palette[c - 1u].rho < rho; };
    const Aabb ob = o.bounds();
    const Eigen::Vector3i a = w->localIndex(ob.min).cwiseMax(0);
    const Eigen::Vector3i b = w->localIndex(ob.max).cwiseMin(w->n - Eigen::Vector3i::Ones());
    if ((a.array() > b.array()).any()) continue;
    const Eigen::Vector3i qa = a + w->shift, qb = b + w->shift;
    for (int bx = qa.x() / kBrick; bx <= qb.x() / kBrick; ++bx)
      for (int by = qa.y() / kBrick; by <= qb.y() / kBrick; ++by)
        for (int bz = qa.z() / kBrick; bz <= qb.z() / kBrick; ++bz) {
          const Eigen::Vector3i q0(bx * kBrick, by * kBrick, bz * kBrick);
          const std::uint32_t e = w->brickEntry(bx, by, bz);
          const Vec3 bmin(qmin(0, q0.x()), qmin(1, q0.y()), qmin(2, q0.z()));
          const Vec3 bmax(qmin(0, q0.x() + kBrick), qmin(1, q0.y() + kBrick), qmin(2, q0.z() + kBrick));
          if (!cubeMeetsObstacle(o, bmin, bmax)) continue;
          if ((e == 0 || w->slot_uniform[e - 1]) && w->brickInGrid(bx, by, bz) && cubeInsideObstacle(o, bmin, bmax)) {
            if (wins(e == 0 ? std::uint16_t{0} : w->brickCells(e)[0])) w->setBrickUniform(bx, by, bz, k);
            continue;
          }
          std::uint16_t* cells = nullptr;
          for (int x = std::max(q0.x(), qa.x()); x < q0.x() + kBrick && x <= qb.x(); ++x)
            for (int y = std::max(q0.y(), qa.y()); y < q0.y() + kBrick && y <= qb.y(); ++y)
              for (int z = std::max(q0.z(), qa.z()); z < q0.z() + kBrick && z <= qb.z(); ++z) {
                const Vec3 cmin(qmin(0, x), qmin(1, y), qmin(2, z));
                const Vec3 cmax(qmin(0, x + 1), qmin(1, y + 1), qmin(2, z + 1));
                if (!cubeMeetsObstacle(o, cmin, cmax)) continue;
                const int ci = cellInBrick(x, y, z);
                const std::uint32_t cur = w->brickEntry(bx, by, bz);
                if (!wins(cur == 0 ? std::uint16_t{0} : w->brickCells(cur)[ci])) continue;
                if (!cells) cells = w->writableBrick(bx, by, bz);
                cells[ci] = k;
              }
        }
  }
  finish(*w);
  return VoxelWorld(std::move(w));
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
  if (h.state == Impl::EdtState::Candidate && w.f == 1 &&
      w.cubeDistance2(p_W, h.obstacle - w.shift) <= radius * radius)
    return false;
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
  // Near voxels the exact local search gives the step, up to one field cell (a voxel when the
  // field is at voxel resolution, as before tiling).
  const double local_window = radius + w.R;
  double t = 0.0;
  for (;;) {
    const Vec3 x = a_W + t * dir;
    const double lb = w.edtLowerBound(w.edtAt(w.localIndex(x)));
    double step = lb - radius;
    if (step < w.R) {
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
  const Eigen::Vector3i o = w.lo - w.shift;
  w.forEachBrick([&](int bx, int by, int bz, std::uint32_t e) {
    const std::uint16_t* cells = w.brickCells(e);
    for (int x = 0; x < kBrick; ++x)
      for (int y = 0; y < kBrick; ++y)
        for (int z = 0; z < kBrick; ++z)
          if (cells[cellInBrick(x, y, z)] != 0)
            out.emplace_back(o.x() + bx * kBrick + x, o.y() + by * kBrick + y, o.z() + bz * kBrick + z);
  });
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  });
  return out;
}

double VoxelWorld::edtDistance(const Vec3& p_W) const {
  const Impl& w = *impl_;
  const Eigen::Vector3i c = w.localIndex(p_W);
  if (!w.inGrid(c) || w.occupied == 0) return kInf;
  const Impl::EdtHit h = w.edtAt(c);
  return h.state == Impl::EdtState::Candidate ? h.centre_distance : kInf;
}

std::size_t VoxelWorld::storedBrickCells() const { return impl_->stored_cells; }
std::size_t VoxelWorld::distanceFieldCells() const { return impl_->field_cells.load(); }
std::size_t VoxelWorld::distanceTilesBuilt() const { return impl_->tiles_built.load(); }
double VoxelWorld::distanceCellSize() const { return impl_->R; }

}  // namespace gapf::planning
