#include "gapf/scene/world.hpp"

#include "world_fields.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

namespace gapf::scene {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// 2D footprints used only to keep generated objects apart.
struct Footprint {
  Eigen::Vector2d lo, hi;
};

class Generator {
 public:
  Generator(const WorldGenConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int uniInt(int a, int b) { return b <= a ? a : std::uniform_int_distribution<int>(a, b)(rng_); }
  bool chance(double p) { return uni(0.0, 1.0) < p; }
  std::uint64_t look() { return rng_(); }

  SceneWorld run(std::uint64_t seed) {
    SceneWorld w;
    w.seed = seed;
    w.ground_look = look();
    const double hx = 0.5 * cfg_.size_x, hy = 0.5 * cfg_.size_y;
    w.area.min = Vec3(-hx, -hy, 0.0);
    w.area.max = Vec3(hx, hy, 30.0);
    lo_ = Eigen::Vector2d(-hx, -hy);
    hi_ = Eigen::Vector2d(hx, hy);

    makeRoads(w);
    makeBuildings(w);
    makeSignsAndPoles(w);
    makeTrees(w);
    makeCars(w);

    double top = 10.0;
    for (const auto& t : w.trees) top = std::max(top, t.canopyCentre().z() + t.canopy_radius);
    for (const auto& p : w.poles) top = std::max(top, p.height);
    for (const auto& b : w.buildings) top = std::max(top, b.height);
    w.area.max.z() = std::ceil(top + 2.0);
    return w;
  }

 private:
  Eigen::Vector2d randomPoint(double margin) {
    return {uni(lo_.x() + margin, hi_.x() - margin), uni(lo_.y() + margin, hi_.y() - margin)};
  }

  double roadDistance(const Eigen::Vector2d& p, const SceneWorld& w, double* road_width = nullptr,
                      Eigen::Vector2d* dir = nullptr) const {
    double best = 1e18;
    for (const auto& r : w.roads) {
      for (size_t i = 0; i + 1 < r.points_W.size(); ++i) {
        const Eigen::Vector2d a = r.points_W[i], b = r.points_W[i + 1];
        const Eigen::Vector2d ab = b - a;
        const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const double d = (a + t * ab - p).norm() - 0.5 * r.width;
        if (d < best) {
          best = d;
          if (road_width) *road_width = r.width;
          if (dir) *dir = ab.normalized();
        }
      }
    }
    return best;
  }

  bool freeOf(const Footprint& f, double margin) const {
    for (const auto& o : taken_) {
      if (f.lo.x() - margin < o.hi.x() && f.hi.x() + margin > o.lo.x() && f.lo.y() - margin < o.hi.y() &&
          f.hi.y() + margin > o.lo.y())
        return false;
    }
    return true;
  }
  static Footprint square(const Eigen::Vector2d& c, double r) {
    return {c.array() - r, c.array() + r};
  }
  bool inside(const Footprint& f) const {
    return f.lo.x() >= lo_.x() && f.lo.y() >= lo_.y() && f.hi.x() <= hi_.x() && f.hi.y() <= hi_.y();
  }

  void makeRoads(SceneWorld& w) {
    const int n = uniInt(cfg_.min_roads, cfg_.max_roads);
    if (cfg_.town) {
      // Straight streets along x or y (buildings are axis-aligned, so rows line up with them):
      // side streets, avenues and boulevards.
      const bool first_x = chance(0.5);
      for (int i = 0; i < n; ++i) {
        Road r;
        const double kind = uni(0, 1);
        r.width = kind < 0.45 ? uni(6.0, 9.0) : kind < 0.85 ? uni(10.0, 16.0) : uni(18.0, 28.0);
        r.centre_line = chance(0.85);
        const bool along_x = (i % 2 == 0) == first_x;
        const double off = uni(-0.4, 0.4) * (along_x ? cfg_.size_y : cfg_.size_x);
        const double len = std::hypot(cfg_.size_x, cfg_.size_y) * 0.75;
        if (along_x) r.points_W = {Eigen::Vector2d(-len, off), Eigen::Vector2d(len, off)};
        else r.points_W = {Eigen::Vector2d(off, -len), Eigen::Vector2d(off, len)};
        w.roads.push_back(r);
      }
      return;
    }
    for (int i = 0; i < n; ++i) {
      Road r;
      r.width = uni(4.0, 9.0);
      r.centre_line = chance(0.7);
      const Eigen::Vector2d c = randomPoint(0.25 * std::min(cfg_.size_x, cfg_.size_y));
      const double a = uni(0.0, M_PI);
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      const double len = std::hypot(cfg_.size_x, cfg_.size_y) * 0.75;
      const Eigen::Vector2d n2(-d.y(), d.x());
      // A gentle bend in the middle for variety.
      const Eigen::Vector2d mid = c + n2 * uni(-0.08, 0.08) * len;
      r.points_W = {c - d * len, mid, c + d * len};
      w.roads.push_back(r);
    }
  }

  // True when the footprint keeps `margin` from every road edge (edges sampled every 2 m).
  bool clearOfRoads(const Footprint& f, const SceneWorld& w, double margin) const {
    const int nx = std::max(2, static_cast<int>((f.hi.x() - f.lo.x()) / 2.0) + 1);
    const int ny = std::max(2, static_cast<int>((f.hi.y() - f.lo.y()) / 2.0) + 1);
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j <= ny; ++j) {
        if (i != 0 && i != nx && j != 0 && j != ny && (i + j) % 3 != 0) continue;  // edges + a sparse interior
        const Eigen::Vector2d q(f.lo.x() + (f.hi.x() - f.lo.x()) * i / nx, f.lo.y() + (f.hi.y() - f.lo.y()) * j / ny);
        if (roadDistance(q, w) < margin) return false;
      }
    return true;
  }

  void makeTownBuildings(SceneWorld& w) {
    const int n = uniInt(cfg_.min_buildings, cfg_.max_buildings);
    for (int tries = 0; tries < n * 60 && static_cast<int>(w.buildings.size()) < n; ++tries) {
      Building b;
      // Kinds with real proportions: garage/shed, house, villa/mid-rise, long block, hall/arena.
      const double k = uni(0, 1);
      double along, depth, gable_p;
      if (k < 0.14) along = uni(3.0, 7.5), depth = uni(3.0, 6.0), b.height = uni(2.4, 3.6), gable_p = 0.3;
      else if (k < 0.42) along = uni(7.0, 15.0), depth = uni(7.0, 12.0), b.height = uni(4.0, 10.0), gable_p = 0.7;
      else if (k < 0.62) along = uni(14.0, 30.0), depth = uni(11.0, 22.0), b.height = uni(6.0, 22.0), gable_p = 0.3;
      else if (k < 0.88) along = uni(25.0, 75.0), depth = uni(10.0, 17.0), b.height = uni(9.0, 36.0), gable_p = 0.12;
      else along = uni(35.0, 95.0), depth = uni(28.0, 70.0), b.height = uni(7.0, 22.0), gable_p = 0.05;
      Eigen::Vector2d c, dir(1, 0);
      const bool by_road = chance(0.65) && roadside(w, uni(2.0, 10.0) + 0.5 * depth, c, dir);
      if (!by_road) {
        c = randomPoint(0.5 * std::max(along, depth) + 1.0);
        if (chance(0.5)) dir = Eigen::Vector2d(0, 1);
      }
      const bool long_x = std::abs(dir.x()) > std::abs(dir.y());
      b.size_x = long_x ? along : depth;
      b.size_y = long_x ? depth : along;
      Footprint f{c - Eigen::Vector2d(0.5 * b.size_x, 0.5 * b.size_y), c + Eigen::Vector2d(0.5 * b.size_x, 0.5 * b.size_y)};
      if (!inside(f) || !freeOf(f, 2.0) || !clearOfRoads(f, w, 1.5)) continue;
      b.roof = chance(gable_p) ? RoofStyle::Gable : RoofStyle::Flat;
      if (b.roof == RoofStyle::Gable) raiseGable(b);
      placeBuilding(w, b, c, f);
      // Street frontage: neighbours of similar depth and height continue the row along the road.
      if (!by_road || !chance(0.6)) continue;
      const Eigen::Vector2d along_dir = long_x ? Eigen::Vector2d(chance(0.5) ? 1 : -1, 0) : Eigen::Vector2d(0, chance(0.5) ? 1 : -1);
      Eigen::Vector2d prev = c;
      double prev_along = along;
      const int n_row = uniInt(1, 5);
      for (int m = 0; m < n_row && static_cast<int>(w.buildings.size()) < n; ++m) {
        Building nb = b;
        const double along2 = std::clamp(along * uni(0.6, 1.4), 5.0, 80.0);
        const Eigen::Vector2d c2 = prev + along_dir * (0.5 * prev_along + uni(2.1, 6.0) + 0.5 * along2);
        nb.size_x = long_x ? along2 : depth * uni(0.9, 1.1);
        nb.size_y = long_x ? depth * uni(0.9, 1.1) : along2;
        nb.height = std::max(2.5, b.height * uni(0.7, 1.3));
        if (nb.roof == RoofStyle::Gable) raiseGable(nb);
        const Footprint f2{c2 - Eigen::Vector2d(0.5 * nb.size_x, 0.5 * nb.size_y), c2 + Eigen::Vector2d(0.5 * nb.size_x, 0.5 * nb.size_y)};
        if (!inside(f2) || !freeOf(f2, 2.0) || !clearOfRoads(f2, w, 1.5)) break;
        placeBuilding(w, nb, c2, f2);
        prev = c2;
        prev_along = along2;
      }
    }
  }

  // A gable's rise: 0.2-0.45 of the short side, at most half the height, over 2.5 m of wall.
  void raiseGable(Building& b) {
    b.roof_height = std::min(uni(0.2, 0.45) * std::min(b.size_x, b.size_y), 0.5 * b.height);
    b.height = std::max(b.height, b.roof_height + 2.5);
  }

  // Adds b centred at c on footprint f (its look drawn now) and marks the footprint taken.
  void placeBuilding(SceneWorld& w, Building b, const Eigen::Vector2d& c, const Footprint& f) {
    add(w.buildings, b, &Building::centre_W, c, "B");
    taken_.push_back(f);
  }

  // Appends o, standing at the ground point c (its field `at`), to `list` with its look drawn now
  // and the id `prefix` + its index.
  template <class T>
  void add(std::vector<T>& list, T o, Vec3 T::*at, const Eigen::Vector2d& c, const char* prefix) {
    o.*at = Vec3(c.x(), c.y(), 0.0);
    o.look = look();
    o.id = prefix + std::to_string(list.size());
    list.push_back(o);
  }

  void makeBuildings(SceneWorld& w) {
    if (cfg_.town) return makeTownBuildings(w);
    const int n = uniInt(cfg_.min_buildings, cfg_.max_buildings);
    for (int tries = 0; tries < n * 40 && static_cast<int>(w.buildings.size()) < n; ++tries) {
      Building b;
      b.size_x = uni(cfg_.building_size_min, cfg_.building_size_max);
      b.size_y = std::clamp(b.size_x * uni(0.5, 1.6), cfg_.building_size_min, cfg_.building_size_max);
      const Eigen::Vector2d c = randomPoint(0.5 * std::max(b.size_x, b.size_y) + 1.0);
      Footprint f{c - Eigen::Vector2d(0.5 * b.size_x, 0.5 * b.size_y),
                  c + Eigen::Vector2d(0.5 * b.size_x, 0.5 * b.size_y)};
      if (!inside(f) || !freeOf(f, 3.0)) continue;
      // The footprint's corners and centre keep 2.5 m from any road edge.
      bool on_road = false;
      for (const Eigen::Vector2d& q : {c, f.lo, f.hi, Eigen::Vector2d(f.lo.x(), f.hi.y()),
                                       Eigen::Vector2d(f.hi.x(), f.lo.y())})
        if (roadDistance(q, w) < 2.5) on_road = true;
      if (on_road || roadDistance(c, w) < 0.5 * std::hypot(b.size_x, b.size_y) + 2.5) continue;
      b.height = uni(cfg_.building_height_min, cfg_.building_height_max);
      b.roof = chance(0.5) ? RoofStyle::Gable : RoofStyle::Flat;
      if (b.roof == RoofStyle::Gable) raiseGable(b);
      placeBuilding(w, b, c, f);
    }
  }

  // Roadside point at an offset from the edge of a random road; false without roads.
  bool roadside(const SceneWorld& w, double offset, Eigen::Vector2d& p, Eigen::Vector2d& dir,
                bool lane = false) {
    if (w.roads.empty()) return false;
    const Road& r = w.roads[uniInt(0, static_cast<int>(w.roads.size()) - 1)];
    const size_t seg = static_cast<size_t>(uniInt(0, static_cast<int>(r.points_W.size()) - 2));
    const Eigen::Vector2d a = r.points_W[seg], b = r.points_W[seg + 1];
    dir = (b - a).normalized();
    const Eigen::Vector2d n2(-dir.y(), dir.x());
    p = a + uni(0.0, 1.0) * (b - a) + n2 * (chance(0.5) ? 1.0 : -1.0) * (lane ? 0.25 * r.width : 0.5 * r.width + offset);
    return true;
  }

  void makeSignsAndPoles(SceneWorld& w) {
    const int n_poles = uniInt(cfg_.min_poles, cfg_.max_poles);
    for (int tries = 0; tries < n_poles * 40 && static_cast<int>(w.poles.size()) < n_poles; ++tries) {
      Pole p;
      p.radius = uni(cfg_.pole_radius_min, cfg_.pole_radius_max);
      p.height = uni(cfg_.pole_height_min, cfg_.pole_height_max);
      Eigen::Vector2d c, dir;
      if (!(chance(cfg_.town ? 0.85 : 0.7) && roadside(w, uni(0.8, 3.0), c, dir))) c = randomPoint(2.0);
      const Footprint f = square(c, p.radius);
      if (!inside(f) || !freeOf(f, 1.5) || roadDistance(c, w) < 0.5) continue;
      add(w.poles, p, &Pole::base_W, c, "P");
      taken_.push_back(f);
    }
    const int n_signs = uniInt(cfg_.min_signs, cfg_.max_signs);
    for (int tries = 0; tries < n_signs * 40 && static_cast<int>(w.signs.size()) < n_signs; ++tries) {
      Sign s;
      s.plate_w = uni(0.8, 2.0);
      s.plate_h = std::clamp(s.plate_w * uni(0.5, 1.1), 0.6, 1.6);
      s.height = uni(3.0, 4.2);
      s.pole_radius = uni(0.04, 0.08) * (s.plate_w > 1.5 ? 1.4 : 1.0);
      Eigen::Vector2d c, dir(0, 1);
      const bool by_road = chance(0.8) && roadside(w, uni(0.6, 2.0), c, dir);
      if (!by_road) c = randomPoint(2.0);
      const double r = 0.5 * s.plate_w;
      const Footprint f = square(c, r);
      if (!inside(f) || !freeOf(f, 1.0) || roadDistance(c, w) < r * 0.5) continue;
      // Plates face the traffic (normal along the road), or a random direction off-road.
      const double along = std::atan2(dir.x(), dir.y()) / kDegToRad;  // heading of dir
      s.heading_deg = std::fmod((by_road ? along + (chance(0.5) ? 0.0 : 180.0) + uni(-15, 15) : uni(0, 360)) + 720.0, 360.0);
      add(w.signs, s, &Sign::base_W, c, "S");
      taken_.push_back(f);
    }
  }

  Tree randomTree() {
    Tree t;
    t.canopy_radius = uni(cfg_.tree_canopy_radius_min, cfg_.tree_canopy_radius_max);
    t.trunk_radius = std::clamp(t.canopy_radius * uni(0.06, 0.1), 0.1, 0.5);
    t.trunk_height = cfg_.town ? uni(1.0, 0.9 * t.canopy_radius + 1.5) : uni(0.8, 3.5);
    return t;
  }

  // Street-tree rows along the roads, then clumps whose crowns touch and overlap, then scattered
  // trees (town layout).
  void makeTownTrees(SceneWorld& w) {
    const int n = uniInt(cfg_.min_trees, cfg_.max_trees);
    std::vector<Footprint> trees;
    auto tryPlace = [&](Tree t, const Eigen::Vector2d& c, double overlap) {
      const Footprint f = square(c, t.canopy_radius);
      if (!inside(f) || !freeOf(f, 0.5) || roadDistance(c, w) < t.canopy_radius * 0.35) return false;
      for (const auto& o : w.trees) {
        const double d = (Eigen::Vector2d(o.base_W.x(), o.base_W.y()) - c).norm();
        if (d < overlap * (o.canopy_radius + t.canopy_radius)) return false;
      }
      add(w.trees, t, &Tree::base_W, c, "T");
      trees.push_back(f);
      return true;
    };
    for (const auto& r : w.roads) {
      if (!chance(0.6) || static_cast<int>(w.trees.size()) >= n) continue;
      const Eigen::Vector2d a = r.points_W.front(), b = r.points_W.back();
      const Eigen::Vector2d d = (b - a).normalized(), nrm(-d.y(), d.x());
      const double rr = uni(std::max(cfg_.tree_canopy_radius_min, 1.8), std::min(cfg_.tree_canopy_radius_max, 5.0));
      const double spacing = uni(1.6, 3.0) * rr;
      const int sides = chance(0.5) ? 2 : 1;
      const double sgn0 = chance(0.5) ? 1.0 : -1.0;
      for (int sd = 0; sd < sides; ++sd) {
        const double off = 0.5 * r.width + uni(0.6, 1.2) * rr;
        const double sgn = sd == 0 ? sgn0 : -sgn0;
        for (double s = -(b - a).norm() * 0.5; s < (b - a).norm() * 0.5; s += spacing * uni(0.85, 1.15)) {
          if (static_cast<int>(w.trees.size()) >= n) break;
          Tree t = randomTree();
          t.canopy_radius = rr * uni(0.85, 1.15);
          t.trunk_radius = std::clamp(t.canopy_radius * uni(0.06, 0.1), 0.1, 0.5);
          const Eigen::Vector2d c = 0.5 * (a + b) + d * s + nrm * (sgn * off);
          tryPlace(t, c, 0.5);
        }
      }
    }
    std::vector<Eigen::Vector2d> clumps;
    const int n_clumps = uniInt(0, 4);
    for (int i = 0; i < n_clumps; ++i) clumps.push_back(randomPoint(15.0));
    for (int tries = 0; tries < n * 40 && static_cast<int>(w.trees.size()) < n; ++tries) {
      Tree t = randomTree();
      if (!clumps.empty() && chance(0.65)) {
        const auto& g = clumps[uniInt(0, static_cast<int>(clumps.size()) - 1)];
        std::normal_distribution<double> nd(0.0, 9.0);
        tryPlace(t, g + Eigen::Vector2d(nd(rng_), nd(rng_)), 0.55);
      } else {
        tryPlace(t, randomPoint(t.canopy_radius), 0.9);
      }
    }
    taken_.insert(taken_.end(), trees.begin(), trees.end());
  }

  void makeTrees(SceneWorld& w) {
    if (cfg_.town) return makeTownTrees(w);
    const int n = uniInt(cfg_.min_trees, cfg_.max_trees);
    // A few groves plus scattered trees: real fields have both.
    std::vector<Eigen::Vector2d> groves;
    const int n_groves = uniInt(0, 3);
    for (int i = 0; i < n_groves; ++i) groves.push_back(randomPoint(10.0));
    std::vector<Footprint> trees;  // trees may touch each other but not other objects
    for (int tries = 0; tries < n * 40 && static_cast<int>(w.trees.size()) < n; ++tries) {
      Tree t;
      t.canopy_radius = uni(cfg_.tree_canopy_radius_min, cfg_.tree_canopy_radius_max);
      t.trunk_radius = std::clamp(t.canopy_radius * uni(0.06, 0.1), 0.1, 0.4);
      t.trunk_height = uni(0.8, 3.5);
      Eigen::Vector2d c;
      if (!groves.empty() && chance(0.6)) {
        const auto& g = groves[uniInt(0, static_cast<int>(groves.size()) - 1)];
        std::normal_distribution<double> nd(0.0, 8.0);
        c = g + Eigen::Vector2d(nd(rng_), nd(rng_));
      } else {
        c = randomPoint(t.canopy_radius);
      }
      const Footprint f = square(c, t.canopy_radius);
      if (!inside(f) || !freeOf(f, 0.5) || roadDistance(c, w) < t.canopy_radius * 0.7) continue;
      bool crowded = false;
      for (const auto& o : w.trees) {
        const double d = (Eigen::Vector2d(o.base_W.x(), o.base_W.y()) - c).norm();
        if (d < 0.9 * (o.canopy_radius + t.canopy_radius)) crowded = true;
      }
      if (crowded) continue;
      add(w.trees, t, &Tree::base_W, c, "T");
      trees.push_back(f);
    }
    taken_.insert(taken_.end(), trees.begin(), trees.end());
  }

  // A point on a lane of a random road (any lateral position inside the carriageway) or, with
  // `parked`, along its edge; dir = the road direction.
  bool lanePoint(const SceneWorld& w, double half_width, bool parked, Eigen::Vector2d& p, Eigen::Vector2d& dir) {
    if (w.roads.empty()) return false;
    const Road& r = w.roads[uniInt(0, static_cast<int>(w.roads.size()) - 1)];
    const Eigen::Vector2d a = r.points_W.front(), b = r.points_W.back();
    dir = (b - a).normalized();
    const Eigen::Vector2d n2(-dir.y(), dir.x());
    const double half = 0.5 * r.width - half_width - 0.3;
    if (half <= 0.0) return false;
    const double lat = parked ? (chance(0.5) ? half : -half) : uni(-half, half);
    p = a + uni(0.0, 1.0) * (b - a) + n2 * lat;
    return true;
  }

  // Oriented rectangle's axis-aligned footprint.
  static Footprint rectFootprint(const Eigen::Vector2d& c, const Eigen::Vector2d& dir, double length, double width) {
    const double ex = 0.5 * (std::abs(dir.x()) * length + std::abs(dir.y()) * width);
    const double ey = 0.5 * (std::abs(dir.y()) * length + std::abs(dir.x()) * width);
    return {c - Eigen::Vector2d(ex, ey), c + Eigen::Vector2d(ex, ey)};
  }

  // A car, bus or person of uniform random size, drawn in the order length, width, height.
  Car randomCar(double length_min, double length_max, double width_min, double width_max, double height_min, double height_max) {
    Car c;
    c.length = uni(length_min, length_max);
    c.width = uni(width_min, width_max);
    c.height = uni(height_min, height_max);
    return c;
  }

  // Places c at p facing along dir (either way) if its footprint is free; false where it is not.
  bool addVehicle(SceneWorld& w, Car c, const Eigen::Vector2d& p, Eigen::Vector2d dir, double margin) {
    const Footprint f = rectFootprint(p, dir, c.length, c.width);
    if (!inside(f) || !freeOf(f, margin)) return false;
    c.heading_deg = std::fmod(std::atan2(dir.x(), dir.y()) / kDegToRad + (chance(0.5) ? 180.0 : 0.0) + 360.0, 360.0);
    add(w.cars, c, &Car::centre_W, p, "V");
    taken_.push_back(f);
    return true;
  }

  // Town distractors: cars on lanes and parked, buses on lanes, people anywhere off the roads'
  // carriageways and buildings.
  void makeTownCars(SceneWorld& w) {
    const int n = uniInt(cfg_.min_cars, cfg_.max_cars);
    for (int tries = 0; tries < n * 20 && static_cast<int>(w.cars.size()) < n; ++tries) {
      const bool van = chance(0.12);
      const Car c = van ? randomCar(5.0, 7.0, 1.9, 2.3, 2.0, 2.8) : randomCar(3.6, 5.2, 1.65, 2.0, 1.35, 1.9);
      Eigen::Vector2d p, dir;
      if (!(chance(0.85) && lanePoint(w, 0.5 * c.width, chance(0.35), p, dir))) {
        p = randomPoint(4.0);
        dir = chance(0.5) ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
      }
      addVehicle(w, c, p, dir, 0.4);
    }
    const int n_bus = uniInt(cfg_.min_buses, cfg_.max_buses);
    for (int tries = 0, made = 0; tries < n_bus * 20 && made < n_bus; ++tries) {
      const Car c = randomCar(9.0, 18.0, 2.4, 2.6, 2.9, 3.4);
      Eigen::Vector2d p, dir;
      if (!lanePoint(w, 0.5 * c.width, false, p, dir)) break;
      if (addVehicle(w, c, p, dir, 0.6)) ++made;
    }
    const int n_people = uniInt(cfg_.min_people, cfg_.max_people);
    for (int tries = 0, made = 0; tries < n_people * 10 && made < n_people; ++tries) {
      const Car c = randomCar(0.4, 0.6, 0.3, 0.45, 1.55, 1.9);
      const Eigen::Vector2d p = randomPoint(2.0);
      if (roadDistance(p, w) < 0.0 && chance(0.85)) continue;  // mostly on pavements and plazas
      const double a = uni(0, 2 * M_PI);
      if (addVehicle(w, c, p, Eigen::Vector2d(std::cos(a), std::sin(a)), 0.15)) ++made;
    }
  }

  void makeCars(SceneWorld& w) {
    if (cfg_.town) return makeTownCars(w);
    const int n = uniInt(cfg_.min_cars, cfg_.max_cars);
    for (int tries = 0; tries < n * 40 && static_cast<int>(w.cars.size()) < n; ++tries) {
      Car c = randomCar(3.8, 5.2, 1.65, 2.0, 1.35, 1.9);
      Eigen::Vector2d p, dir;
      if (!w.roads.empty() && chance(0.8)) {
        // On a lane: a quarter of the road width from its centre line.
        roadside(w, 0.0, p, dir, /*lane=*/true);
      } else {
        p = randomPoint(4.0);
        const double a = uni(0, 2 * M_PI);
        dir = Eigen::Vector2d(std::cos(a), std::sin(a));
      }
      const Footprint f = square(p, 0.5 * c.length);
      if (!inside(f) || !freeOf(f, 0.3)) continue;
      c.heading_deg = std::fmod(std::atan2(dir.x(), dir.y()) / kDegToRad + (chance(0.5) ? 180.0 : 0.0) + 360.0, 360.0);
      add(w.cars, c, &Car::centre_W, p, "V");
      taken_.push_back(f);
    }
  }

  const WorldGenConfig& cfg_;
  std::mt19937_64 rng_;
  Eigen::Vector2d lo_, hi_;
  std::vector<Footprint> taken_;
};

}  // namespace

std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index) {
  return splitmix64(seed ^ splitmix64(index * 0xD1B54A32D192ED03ull + 1));
}

WorldGenConfig townWorldGenConfig() {
  WorldGenConfig c;
  c.town = true;
  c.size_x = c.size_y = 260.0;
  c.min_roads = 1, c.max_roads = 5;
  c.min_buildings = 10, c.max_buildings = 50;
  c.min_trees = 12, c.max_trees = 90;
  c.min_poles = 6, c.max_poles = 24;
  c.min_signs = 4, c.max_signs = 14;
  c.min_cars = 5, c.max_cars = 60;
  c.min_buses = 0, c.max_buses = 4;
  c.min_people = 0, c.max_people = 70;
  c.tree_canopy_radius_min = 1.5, c.tree_canopy_radius_max = 7.0;
  c.pole_radius_min = 0.1, c.pole_radius_max = 0.3;
  c.pole_height_min = 5.0, c.pole_height_max = 14.0;
  return c;
}

SceneWorld generateWorld(const WorldGenConfig& cfg, std::uint64_t seed) {
  if (!(cfg.size_x > 20.0) || !(cfg.size_y > 20.0))
    throw std::invalid_argument("world generator: size_x and size_y must exceed 20 m");
  return Generator(cfg, seed).run(seed);
}

namespace {
// One primitive of the ground truth; the caller sets its size.
gapf::Obstacle primitive(const std::string& id, gapf::Shape shape, ObstacleClass cls, const Vec3& p_W) {
  gapf::Obstacle o;
  o.id = id;
  o.shape = shape;
  o.cls = cls;
  o.p_W = p_W;
  return o;
}
}  // namespace

std::vector<gapf::Obstacle> toObstacles(const SceneWorld& world) {
  std::vector<gapf::Obstacle> out;
  for (const auto& t : world.trees) {
    out.push_back(primitive(t.id, gapf::Shape::Sphere, ObstacleClass::Tree, t.canopyCentre()));
    out.back().radius = t.canopy_radius;
  }
  for (const auto& p : world.poles) {
    out.push_back(primitive(p.id, gapf::Shape::Column, ObstacleClass::Pole, p.base_W));
    out.back().radius = p.radius;
    out.back().height = p.height;
  }
  for (const auto& s : world.signs) {
    out.push_back(primitive(s.id, gapf::Shape::Column, ObstacleClass::Sign, s.base_W));
    // The plate stands in front of the post: its far corners are this far from the post axis.
    out.back().radius = std::hypot(0.5 * s.plate_w, s.pole_radius + Sign::kPlateThickness);
    out.back().height = s.height;
  }
  for (const auto& b : world.buildings) {
    out.push_back(primitive(b.id, gapf::Shape::Box, ObstacleClass::Building, b.centre_W + Vec3(0, 0, 0.5 * b.height)));
    out.back().half_extents = Vec3(0.5 * b.size_x, 0.5 * b.size_y, 0.5 * b.height);
  }
  return out;
}

namespace {

std::string itemOf(const char* list, size_t i) { return std::string(list) + "[" + std::to_string(i) + "]"; }

// Ids name ground-truth objects in boxes and obstacles, so they must be unique and non-empty.
struct IdCheck {
  std::set<std::string>& ids;
  const std::string& item;
  void text(const char*, const std::string& id) const {
    if (id.empty()) throw std::invalid_argument(item + ".id: must not be empty");
    if (!ids.insert(id).second) throw std::invalid_argument(item + ".id: \"" + id + "\" is used twice");
  }
  void vec3(const char*, const Vec3&) const {}
  void number(const char*, double, fields::Range) const {}
  void optionalNumber(const char*, double, double, fields::Range) const {}
  void look(std::uint64_t) const {}
  void roof(RoofStyle) const {}
};

// Each field within its declared range.
struct RangeCheck {
  const std::string& item;
  void text(const char*, const std::string&) const {}
  void vec3(const char* key, const Vec3& v) const {
    if (!v.allFinite()) throw std::invalid_argument(item + "." + key + ": must be finite");
  }
  void number(const char* key, double v, fields::Range range) const {
    const std::string field = item + "." + key;
    switch (range) {
      case fields::Range::Any: return;
      case fields::Range::Finite:
        if (!std::isfinite(v)) throw std::invalid_argument(field + ": must be finite");
        return;
      case fields::Range::NonNegative:
        if (!std::isfinite(v) || v < 0.0) throw std::invalid_argument(field + ": must be a number >= 0");
        return;
      case fields::Range::Positive:
        if (!std::isfinite(v) || !(v > 0.0)) throw std::invalid_argument(field + ": must be a positive number");
        return;
    }
  }
  void optionalNumber(const char* key, double v, double, fields::Range range) const { number(key, v, range); }
  void look(std::uint64_t) const {}
  void roof(RoofStyle) const {}
};

// Checks across fields, after each object's own ranges.
void crossCheck(const Sign& s, const std::string& item) {
  if (s.plate_h > s.height) throw std::invalid_argument(item + ".plate_h: must not exceed height");
}
void crossCheck(const Building& b, const std::string& item) {
  if (b.roof == RoofStyle::Gable && (!(b.roof_height > 0.0) || !(b.roof_height < b.height)))
    throw std::invalid_argument(item + ".roof_height: a gable roof needs 0 < roof_height < height");
}
template <class T>
void crossCheck(const T&, const std::string&) {}

}  // namespace

void validate(const SceneWorld& w) {
  // First every id (unique across the world), then every object's fields.
  std::set<std::string> ids;
  fields::eachList(w, [&](const auto& list, const char* key) {
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string item = itemOf(key, i);
      auto copy = list[i];  // fields::of takes the object mutably, for the JSON reader
      IdCheck check{ids, item};
      fields::of(check, copy);
    }
  });
  fields::eachList(w, [&](const auto& list, const char* key) {
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string item = itemOf(key, i);
      auto copy = list[i];
      RangeCheck check{item};
      fields::of(check, copy);
      crossCheck(list[i], item);
    }
  });
  for (size_t i = 0; i < w.roads.size(); ++i) {
    const std::string item = itemOf("roads", i), f = item + ".";
    RangeCheck{item}.number("width", w.roads[i].width, fields::Range::Positive);
    if (w.roads[i].points_W.size() < 2) throw std::invalid_argument(f + "points: needs at least 2 points");
    for (const auto& p : w.roads[i].points_W)
      if (!p.allFinite()) throw std::invalid_argument(f + "points: must be finite");
  }
}

}  // namespace gapf::scene
