#include "gapf/mapping/uncertainty.hpp"
#include "gapf/mapping/params.hpp"

#include <algorithm>
#include <stdexcept>

namespace gapf::mapping {

gapf::Obstacle inflatedObstacle(const gapf::Obstacle& o, double horizontal_m, double top_raise_m) {
  gapf::Obstacle g = o;
  switch (o.shape) {
    case gapf::Shape::Sphere:
      // Growing the radius raises the top by the same amount; the centre moves up by the rest.
      g.radius = o.radius + horizontal_m;
      g.p_W.z() += std::max(0.0, top_raise_m - horizontal_m);
      break;
    case gapf::Shape::Column:
      g.radius = o.radius + horizontal_m;
      g.height = o.height + top_raise_m;
      break;
    case gapf::Shape::Box:
      g.half_extents.x() += horizontal_m;
      g.half_extents.y() += horizontal_m;
      g.half_extents.z() += 0.5 * top_raise_m;  // the bottom stays where it is
      g.p_W.z() += 0.5 * top_raise_m;
      break;
  }
  return g;
}

InflatedMap inflateForPlanning(const std::vector<FusedObstacle>& fused, const InflationConfig& cfg,
                               const std::vector<Vec3>& keep_free, double clearance) {
  checkParams(cfg, "inflation");  // the declared ranges (params.cpp): an InputError naming the key
  InflatedMap out;
  for (const FusedObstacle& f : fused) {
    const gapf::Obstacle& o = f.obstacle;
    const double top_z = o.bounds().max.z();
    // The top's upper bound as an absolute height: the foot (ground) plus the upper height.
    const double raise_full = cfg.use_top_bound ? std::max(0.0, f.uncertainty.foot_z_m + f.uncertainty.height_upper_m - top_z) : 0.0;
    const double grow_full = cfg.k_sigma * f.uncertainty.sigma_h_m;
    auto freeAt = [&](double s) {
      const gapf::Obstacle g = inflatedObstacle(o, s * grow_full, s * raise_full);
      for (const Vec3& p : keep_free)
        if (gapf::surfaceDistance(g, p).distance < clearance) return false;
      return true;
    };
    double s = 1.0;
    if (!freeAt(1.0)) {
      double lo = 0.0, hi = 1.0;  // free at lo (or nothing is), not at hi
      for (int it = 0; it < 30; ++it) {
        const double mid = 0.5 * (lo + hi);
        (freeAt(mid) ? lo : hi) = mid;
      }
      s = lo;
    }
    Inflation inf;
    inf.k = s * cfg.k_sigma;
    inf.horizontal_m = s * grow_full;
    inf.top_raise_m = s * raise_full;
    inf.reduced = s < 1.0;
    out.obstacles.push_back(inflatedObstacle(o, inf.horizontal_m, inf.top_raise_m));
    out.inflation.push_back(inf);
  }
  return out;
}

}  // namespace gapf::mapping
