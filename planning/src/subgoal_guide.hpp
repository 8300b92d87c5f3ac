#pragma once
// Internal: G-APF's sub-goal guide (Alg. 3), the global path resampled at <= spacing, which keeps
// the straight segments it was resampled from so that the local stage's per-step question "which
// guide point ahead is the furthest within r of X" can skip whole segments.
#include "gapf/planning/planner.hpp"

#include <vector>

namespace gapf::planning::detail {

class SubgoalGuide {
 public:
  // The points: path.front(), then every segment a -> b cut into n = ceil(|b - a| / spacing)
  // equal parts (capped at 1e5, so a huge free segment cannot overflow the int or exhaust memory;
  // such a guide is just coarser).
  SubgoalGuide(const std::vector<Waypoint>& path, double spacing);

  const std::vector<Vec3>& points() const { return points_; }
  int last() const { return static_cast<int>(points_.size()) - 1; }

  // The largest j in (from, last()] with (points()[j] - x).squaredNorm() <= r2, or `from` when
  // there is none: exactly what scanning every point after `from` returns (the same test on the
  // same points decides), but a segment that a certified distance bound puts beyond r is skipped
  // whole, and on the others only the few points near the line's closest approach are tested.
  int furthestWithin(const Vec3& x, int from, double r2) const;

 private:
  // Points first + k - 1 (k = 1..n) of the guide are a + d * (k / n); lo, hi bound the segment.
  struct Run {
    int first = 0, n = 0;
    Vec3 a = Vec3::Zero(), d = Vec3::Zero(), lo = Vec3::Zero(), hi = Vec3::Zero();
    double length = 0.0, inv_length = 0.0, tol = 0.0;
  };
  std::vector<Vec3> points_;
  std::vector<Run> runs_;
};

}  // namespace gapf::planning::detail
