#include "subgoal_guide.hpp"

#include "gapf/planning/path_processing.hpp"

#include <algorithm>
#include <cmath>

namespace gapf::planning::detail {

SubgoalGuide::SubgoalGuide(const std::vector<Waypoint>& path, double spacing) {
  points_.push_back(path.front().p_W);
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec3& a = path[i - 1].p_W;
    const Vec3& b = path[i].p_W;
    const int n = resampleCount((b - a).norm(), spacing);
    // The tolerance of furthestWithin's bounds: far above the rounding of the points (and of the
    // bounds' own arithmetic), 1e-9 relative to the coordinates.
    const double tol = 1e-9 * (1.0 + a.norm() + b.norm() + (b - a).norm());
    const double length = (b - a).norm();
    runs_.push_back({static_cast<int>(points_.size()), n, a, b - a, a.cwiseMin(b), a.cwiseMax(b), length,
                     length > 1e-12 ? 1.0 / length : 0.0, tol});
    for (int k = 1; k <= n; ++k) points_.push_back(a + (b - a) * (double(k) / n));
  }
}

int SubgoalGuide::furthestWithin(const Vec3& x, int from, double r2) const {
  auto hit = [&](int j) { return (points_[static_cast<size_t>(j)] - x).squaredNorm() <= r2; };
  const double r = std::sqrt(r2), x_tol = 1e-9 * x.norm();
  for (auto run = runs_.rbegin(); run != runs_.rend(); ++run) {
    const int end = run->first + run->n - 1;  // the run's last point
    if (end <= from) break;                   // runs are in index order
    // Every point of the run lies in its segment's box (up to rounding): a box beyond r (with the
    // tolerance) holds no hit, so most runs cost a few comparisons.
    const double tol = run->tol + x_tol;
    const double reach = r + tol;
    const Vec3 out = (run->lo - x).cwiseMax(x - run->hi).cwiseMax(0.0);
    if (!(out.squaredNorm() <= reach * reach)) continue;  // also skips a non-finite x
    int k_lo = std::max(1, from - run->first + 2);
    int k_hi = run->n;
    if (run->length > 1e-12) {
      // The line's closest approach to x and the half-width of the band within r of it (both
      // widened by the tolerance), so a point the exact test accepts is never skipped.
      const Vec3 q = x - run->a;
      const double t0 = q.dot(run->d) * (run->inv_length * run->inv_length);
      const double perp2 = (q - t0 * run->d).squaredNorm();
      if (!(perp2 <= reach * reach)) continue;
      const double half = (std::sqrt(reach * reach - perp2) + tol) * run->inv_length;
      // One index of slack on either side for the rounding of t -> k.
      const double n = run->n;
      k_lo = std::max(k_lo, static_cast<int>(std::clamp(std::floor((t0 - half) * n) - 1.0, 0.0, n)));
      k_hi = std::min(k_hi, static_cast<int>(std::clamp(std::ceil((t0 + half) * n) + 1.0, 0.0, n)));
    }
    for (int k = k_hi; k >= k_lo; --k)
      if (hit(run->first + k - 1)) return run->first + k - 1;
  }
  return from;
}

}  // namespace gapf::planning::detail
