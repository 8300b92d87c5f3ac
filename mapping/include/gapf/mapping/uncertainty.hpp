#pragma once
// The planning world of a map whose obstacles are uncertain (README, "Uncertainty"): each fused
// obstacle grown by k sigma_h horizontally and raised to the upper bound of its top, so that a
// planner keeping the safety radius from the grown shape keeps safety radius + k sigma_h from the
// estimate and the safety radius from the upper bound. Eq. 7's threat distance is not touched.
#include "gapf/mapping/fusion.hpp"
#include "gapf/common/obstacle.hpp"

#include <vector>

namespace gapf::mapping {

struct InflationConfig {
  // k: horizontal inflation in units of sigma_h (the major semi-axis of the position
  // covariance). For a 2D Gaussian, P(|e| <= k sigma_max) >= 1 - exp(-k^2 / 2): 86 % for k = 2,
  // 96 % for k = 2.5. 0 with use_top_bound = false turns the inflation off.
  double k_sigma = 2.0;
  bool use_top_bound = true;  // raise each top to its upper bound
};

// What was applied to one obstacle (recorded in obstacles.json and path.json).
struct Inflation {
  double k = 0.0;             // k used (below k_sigma when a start or goal point forced it)
  double horizontal_m = 0.0;  // k x sigma_h, added to the radius / half-widths
  double top_raise_m = 0.0;   // the top moved up by this much (towards the upper bound)
  bool reduced = false;       // a keep-free point forced less than the configured inflation
};

// `o` grown by `horizontal_m` sideways and its top raised by `top_raise_m` (its bottom stays).
// A sphere grows its radius by horizontal_m and moves up by what the top still lacks.
gapf::Obstacle inflatedObstacle(const gapf::Obstacle& o, double horizontal_m, double top_raise_m);

struct InflatedMap {
  std::vector<gapf::Obstacle> obstacles;  // for planning, in the order of `fused`
  std::vector<Inflation> inflation;
};

// Inflates every fused obstacle. Where a `keep_free` point (start, goal) would lie within
// `clearance` of an inflated obstacle, that obstacle's inflation is scaled down (both terms by
// the same factor, found by bisection) until the point is free, and flagged `reduced`: a mission
// that starts next to a tree must still be plannable, with less margin there.
InflatedMap inflateForPlanning(const std::vector<FusedObstacle>& fused, const InflationConfig& cfg,
                               const std::vector<Vec3>& keep_free, double clearance);

}  // namespace gapf::mapping
