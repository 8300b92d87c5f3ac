// Halls and doors: seeded voxel maps in the shape of game levels (README.md "Generated voxel
// worlds"): each storey's floor plan is cut by a binary space partition into open halls; every
// cut is a wall with narrow doors or a low corridor between two walls with doors into it; large
// halls get a grid of pillars; shafts through the floor slabs join the storeys.
//
// Every free voxel is reachable: a storey's halls are connected by induction over the partition
// (each cut's door opens onto free voxels on both sides, which the two halves' own cuts do not
// block because the doors are carved after every wall and tested against them), and each slab has
// at least one shaft whose footprint is free in the storey below and in the one above.
#include "voxel_grid.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace gapf::bench {
namespace {

struct Rect {
  int lo[2], hi[2];  // inclusive free extent in (x, y)
  int side(int axis) const { return hi[axis] - lo[axis] + 1; }
};

// One cut of the partition: a wall at `at` across `axis` (x = at for axis 0), over the other
// axis's [from, to]; a corridor cut has a second wall at at + corridor + 1 and the corridor
// between them.
struct Cut {
  int axis = 0, at = 0, from = 0, to = 0;
  int corridor = 0;  // corridor width, 0 for a plain wall
};

class Storey {
 public:
  Storey(VoxelGrid& g, const HallsConfig& cfg, Draw& d, int z_lo, int z_hi) : g_(g), cfg_(cfg), d_(d), z_lo_(z_lo), z_hi_(z_hi) {}

  // The halls' walls and corridors.
  void partition() { split({{0, 0}, {g_.size.x() - 1, g_.size.y() - 1}}); }
  // After the shafts: pillars (none over or under a shaft), then the doors.
  void furnish() {
    for (const Rect& hall : halls_) pillars(hall);
    for (const Cut& c : cuts_) {
      if (c.corridor == 0) {
        doors(c, c.at);
      } else {
        doors(c, c.at);
        doors(c, c.at + c.corridor + 1);
      }
    }
  }

 private:
  // Voxel (u along the cut's axis, v along the other) at height z.
  void set(int axis, int u, int v, int z, bool b) { axis == 0 ? g_.set(u, v, z, b) : g_.set(v, u, z, b); }
  bool blocked(int axis, int u, int v, int z) const { return axis == 0 ? g_.isBlocked(u, v, z) : g_.isBlocked(v, u, z); }

  void split(const Rect& r) {
    const int axis = r.side(0) >= r.side(1) ? 0 : 1;  // cut the longer side
    const int len = r.side(axis);
    const int corridor_len = 2 * cfg_.min_hall + cfg_.corridor_width + 2;
    const bool must = len > cfg_.max_hall;
    const bool may = len >= 2 * cfg_.min_hall + 1;
    if (!may || (!must && d_.uniform() < 0.5)) {
      halls_.push_back(r);
      return;
    }
    Cut c;
    c.axis = axis;
    c.from = r.lo[1 - axis];
    c.to = r.hi[1 - axis];
    if (len >= corridor_len && d_.uniform() < cfg_.corridor_probability) c.corridor = cfg_.corridor_width;
    const int thick = c.corridor == 0 ? 1 : c.corridor + 2;  // voxels the cut takes across
    c.at = d_.between(r.lo[axis] + cfg_.min_hall, r.hi[axis] - cfg_.min_hall - thick + 1);
    for (int v = c.from; v <= c.to; ++v)
      for (int z = z_lo_; z <= z_hi_; ++z) {
        set(axis, c.at, v, z, true);
        if (c.corridor == 0) continue;
        set(axis, c.at + c.corridor + 1, v, z, true);
        // A low corridor: solid above its ceiling.
        if (z >= z_lo_ + cfg_.corridor_height)
          for (int u = c.at + 1; u <= c.at + c.corridor; ++u) set(axis, u, v, z, true);
      }
    cuts_.push_back(c);
    Rect a = r, b = r;
    a.hi[axis] = c.at - 1;
    b.lo[axis] = c.at + thick;
    split(a);
    split(b);
  }

  void pillars(const Rect& r) {
    const int s = cfg_.pillar_spacing;
    if (r.side(0) < 2 * s || r.side(1) < 2 * s) return;
    // Pillars keep 4 voxels from the hall's walls, so that doors and their approaches stay open,
    // and a voxel from the shafts in the slabs below and above.
    for (int x = r.lo[0] + 4; x + 1 <= r.hi[0] - 4; x += s)
      for (int y = r.lo[1] + 4; y + 1 <= r.hi[1] - 4; y += s) {
        bool by_shaft = false;
        for (int px = x - 1; px <= x + 2; ++px)
          for (int py = y - 1; py <= y + 2; ++py)
            by_shaft = by_shaft || (z_lo_ > 0 && !g_.isBlocked(px, py, z_lo_ - 1)) ||
                       (z_hi_ + 1 < g_.size.z() && !g_.isBlocked(px, py, z_hi_ + 1));
        if (!by_shaft) g_.fill({x, y, z_lo_}, {x + 1, y + 1, z_hi_}, true);
      }
  }

  // Two doors through the wall at u = wall of cut c, and a third with probability 1/2 (loops, as
  // levels have), each where the voxels in front of it on both sides are free.
  void doors(const Cut& c, int wall) {
    const int n = 2 + (d_.uniform() < 0.5 ? 1 : 0);
    for (int k = 0; k < n; ++k) {
      bool done = false;
      for (int attempt = 0; attempt < 1000 && !done; ++attempt) {
        const int v0 = d_.between(c.from, c.to - cfg_.door_width + 1);
        bool open = true;
        for (int v = v0; v < v0 + cfg_.door_width && open; ++v)
          for (int z = z_lo_; z < z_lo_ + cfg_.door_height && open; ++z)
            open = !blocked(c.axis, wall - 1, v, z) && !blocked(c.axis, wall + 1, v, z);
        if (!open) continue;
        for (int v = v0; v < v0 + cfg_.door_width; ++v)
          for (int z = z_lo_; z < z_lo_ + cfg_.door_height; ++z) set(c.axis, wall, v, z, false);
        done = true;
      }
      if (!done && k == 0) throw std::logic_error("halls: no place for a door");
    }
  }

  VoxelGrid& g_;
  const HallsConfig& cfg_;
  Draw& d_;
  int z_lo_, z_hi_;
  std::vector<Rect> halls_;
  std::vector<Cut> cuts_;
};

}  // namespace

VoxelGrid makeHallsGrid(std::uint64_t seed, const HallsConfig& cfg) {
  if (cfg.min_hall < 10 || cfg.max_hall < 2 * cfg.min_hall + 1 || cfg.storey_height < cfg.corridor_height + 2 ||
      cfg.corridor_height <= cfg.door_height || cfg.door_width < 1 || cfg.shaft_min < 1 || cfg.shaft_max < cfg.shaft_min ||
      cfg.size.minCoeff() < 1 || cfg.size.x() < cfg.min_hall || cfg.size.y() < cfg.min_hall)
    throw std::invalid_argument("halls: inconsistent HallsConfig");
  Draw d(seed);
  VoxelGrid g(cfg.size);
  const int h = cfg.storey_height;
  const int storeys = (cfg.size.z() + h - 1) / h;
  std::vector<Storey> plan;
  plan.reserve(static_cast<std::size_t>(storeys));
  for (int k = 0; k < storeys; ++k) {
    const int z_lo = k == 0 ? 0 : k * h + 1;
    const int z_hi = std::min(cfg.size.z() - 1, (k + 1) * h - 1);
    if (k > 0) g.fill({0, 0, k * h}, {cfg.size.x() - 1, cfg.size.y() - 1, k * h}, true);  // the floor slab
    plan.emplace_back(g, cfg, d, z_lo, z_hi);
    plan.back().partition();
  }
  // Shafts: a footprint (with a 1-voxel margin) clear of walls and corridors just below the slab
  // and just above it.
  for (int k = 1; k < storeys; ++k) {
    int made = 0;
    for (int attempt = 0; attempt < 20000 && made < cfg.shafts_per_slab; ++attempt) {
      const int sx = d.between(cfg.shaft_min, cfg.shaft_max), sy = d.between(cfg.shaft_min, cfg.shaft_max);
      const int x0 = d.between(1, cfg.size.x() - sx - 1), y0 = d.between(1, cfg.size.y() - sy - 1);
      bool clear = true;
      for (int z : {k * h - 1, k * h + 1})
        for (int y = y0 - 1; y <= y0 + sy && clear; ++y)
          for (int x = x0 - 1; x <= x0 + sx && clear; ++x) clear = !g.isBlocked(x, y, z);
      if (!clear) continue;
      g.fill({x0, y0, k * h}, {x0 + sx - 1, y0 + sy - 1, k * h}, false);
      ++made;
    }
    if (made == 0) throw std::logic_error("halls: no place for a shaft");
  }
  for (Storey& st : plan) st.furnish();
  return g;
}

}  // namespace gapf::bench
