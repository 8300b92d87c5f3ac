#include "gapf/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gapf::world {

SegmentBlock CollisionWorld::segmentBlocker(const Vec3& a_W, const Vec3& b_W, double radius) const {
  return {!isSegmentFree(a_W, b_W, radius), 0.0};
}

namespace {
// Samples on a segment of `length` at <= spacing, capped so that a degenerate (huge) segment
// neither overflows the int nor runs for ever; beyond the cap the sampling is coarser.
int sampleCount(double length, double spacing) {
  const double n = std::ceil(length / spacing);
  return n >= 1e6 ? 1000000 : std::max(1, static_cast<int>(n));
}
}  // namespace

double CollisionWorld::segmentClearance(const Vec3& a_W, const Vec3& b_W, double bound, double spacing) const {
  double best = bound;
  const double length = (b_W - a_W).norm();
  if (!(length > 0.0)) return best;
  // Clearance is 1-Lipschitz: every point within c(p) - best of p has clearance >= best, so the
  // samples skip ahead by that much (sphere tracing). Near the minimum it samples at `spacing`;
  // in the open it takes one query per clearance radius.
  const int n = sampleCount(length, spacing);
  const double ds = length / n;
  for (int k = 1; k <= n;) {
    const double c = clearance(a_W + (b_W - a_W) * (double(k) / n));
    best = std::min(best, c);
    const double skip = std::isfinite(c) ? std::floor((c - best) / ds) : double(n);
    k += 1 + static_cast<int>(std::min(skip, double(n)));
  }
  return best;
}

void CollisionWorld::gatherNear(const Vec3& /*p_W*/, double /*reach*/, double /*radius*/, NearSet& near) const {
  near.obstacles.clear();
  near.gathered = false;
}

bool CollisionWorld::isSegmentFreeNear(const NearSet& /*near*/, const Vec3& a_W, const Vec3& b_W, double radius) const {
  return isSegmentFree(a_W, b_W, radius);
}

NearObstacle ThreatField::nearObstacle(int /*index*/, const Vec3& /*p_W*/) const {
  throw std::logic_error("ThreatField::nearObstacle: this world's near set is not exact (exactNearSet() is false)");
}

}  // namespace gapf::world
