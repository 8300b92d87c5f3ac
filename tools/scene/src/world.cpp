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

  void makeBuildings(SceneWorld& w) {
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
      if (b.roof == RoofStyle::Gable) {
        b.roof_height = std::min(uni(0.2, 0.45) * std::min(b.size_x, b.size_y), 0.5 * b.height);
        b.height = std::max(b.height, b.roof_height + 2.5);
      }
      b.centre_W = Vec3(c.x(), c.y(), 0.0);
      b.look = look();
      b.id = "B" + std::to_string(w.buildings.size());
      w.buildings.push_back(b);
      taken_.push_back(f);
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
      if (!(chance(0.7) && roadside(w, uni(0.8, 3.0), c, dir))) c = randomPoint(2.0);
      const Footprint f = square(c, p.radius);
      if (!inside(f) || !freeOf(f, 1.5) || roadDistance(c, w) < 0.5) continue;
      p.base_W = Vec3(c.x(), c.y(), 0.0);
      p.look = look();
      p.id = "P" + std::to_string(w.poles.size());
      w.poles.push_back(p);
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
      s.base_W = Vec3(c.x(), c.y(), 0.0);
      s.look = look();
      s.id = "S" + std::to_string(w.signs.size());
      w.signs.push_back(s);
      taken_.push_back(f);
    }
  }

  void makeTrees(SceneWorld& w) {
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
      t.base_W = Vec3(c.x(), c.y(), 0.0);
      t.look = look();
      t.id = "T" + std::to_string(w.trees.size());
      w.trees.push_back(t);
      trees.push_back(f);
    }
    taken_.insert(taken_.end(), trees.begin(), trees.end());
  }

  void makeCars(SceneWorld& w) {
    const int n = uniInt(cfg_.min_cars, cfg_.max_cars);
    for (int tries = 0; tries < n * 40 && static_cast<int>(w.cars.size()) < n; ++tries) {
      Car c;
      c.length = uni(3.8, 5.2);
      c.width = uni(1.65, 2.0);
      c.height = uni(1.35, 1.9);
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
      c.centre_W = Vec3(p.x(), p.y(), 0.0);
      c.look = look();
      c.id = "V" + std::to_string(w.cars.size());
      w.cars.push_back(c);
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
