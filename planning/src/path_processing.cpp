#include "gapf/planning/path_processing.hpp"

#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace gapf::planning {
namespace {

void validate(const PathProcessingConfig& cfg) { validateParams(cfg, "path processing"); }

double turningAngle(const Vec3& a, const Vec3& p, const Vec3& b) {
  const Vec3 u = p - a, v = b - p;
  const double nu = u.norm(), nv = v.norm();
  if (nu < 1e-12 || nv < 1e-12) return 0.0;
  return std::acos(std::clamp(u.dot(v) / (nu * nv), -1.0, 1.0));
}

// p lies on the segment a-b (within 1e-9 m of it, far below the clearance margin).
bool onSegment(const Vec3& a, const Vec3& p, const Vec3& b) {
  const Vec3 ab = b - a, ap = p - a;
  const double ab2 = ab.squaredNorm(), along = ap.dot(ab);
  return ab2 > 0.0 && along >= 0.0 && along <= ab2 && ap.cross(ab).squaredNorm() < 1e-18 * ab2;
}

// The two checks of a relaxation move of p to q between a and b: are a-q and q-b free? q lies in
// the triangle a-p-b, so every point of either segment is within max(|a-p|, |b-p|) of p: what
// the world can gather once per point (CollisionWorld::gatherNear; a PrimitiveWorld's few
// obstacles there) decides every tried q, instead of two traversals of the whole hierarchy per q
// (the traversals were most of the relaxation's time).
class MoveCheck {
 public:
  MoveCheck(const CollisionWorld& world, double radius) : world_(world), radius_(radius) {}

  void around(const Vec3& a, const Vec3& p, const Vec3& b) {
    const double reach = std::sqrt(std::max((a - p).squaredNorm(), (b - p).squaredNorm()));
    world_.gatherNear(p, reach, radius_, near_);
  }

  bool free(const Vec3& a, const Vec3& q, const Vec3& b) const {
    return world_.isSegmentFreeNear(near_, a, q, radius_) && world_.isSegmentFreeNear(near_, q, b, radius_);
  }

 private:
  const CollisionWorld& world_;
  double radius_;
  world::NearSet near_;
};

// Elastic relaxation (see the header); `radius` already includes the margin.
void relax(const CollisionWorld& world, std::vector<Waypoint>& path, double radius, int iterations, const StopCondition* stop) {
  if (path.size() < 3) return;
  MoveCheck check(world, radius);
  for (int it = 0; it < iterations; ++it) {
    if (stop && stop->expired()) return;
    double moved = 0.0;
    for (size_t k = 1; k + 1 < path.size(); ++k) {
      const Vec3& a = path[k - 1].p_W;
      const Vec3& b = path[k + 1].p_W;
      const Vec3 p = path[k].p_W;
      const Vec3 target = 0.5 * (a + b);
      // A point on the straight line through its neighbours cannot shorten the path by moving
      // (most points are: the resampled insides of straight segments); skip their checks.
      const Vec3 ab = b - a;
      const double ab2 = ab.squaredNorm();
      if (ab2 < 1e-18 || (p - a).cross(ab).squaredNorm() < 1e-18 * ab2) continue;
      check.around(a, p, b);
      for (double t : {1.0, 0.5, 0.25}) {
        const Vec3 q = p + t * (target - p);
        if (check.free(a, q, b)) {
          moved = std::max(moved, (q - p).norm());
          path[k].p_W = q;
          path[k].shortcut = true;
          break;
        }
      }
    }
    if (moved < 1e-5) break;  // converged
  }
}

}  // namespace

int resampleCount(double length, double spacing) {
  const double count = std::ceil(length / spacing);
  return count >= 1e5 ? 100000 : std::max(1, static_cast<int>(count));
}

std::vector<Waypoint> resamplePath(const std::vector<Waypoint>& path, double spacing) {
  if (path.size() < 2) return path;
  // Capped in total too: many huge segments (G-APF's fallback along a 1e11 m guide, 1e6 points)
  // would exhaust memory even with each segment capped; such a path is shortcut as it is.
  // Each segment's count is computed once, and the output reserved (rounds resample often).
  std::vector<int> counts(path.size());
  double total = 0.0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double length = (path[i].p_W - path[i - 1].p_W).norm();
    total += std::ceil(length / spacing);
    counts[i] = resampleCount(length, spacing);
  }
  if (!(total <= 1e6)) return path;
  std::vector<Waypoint> out;
  out.reserve(static_cast<size_t>(total) + path.size());
  out.push_back(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec3& a = path[i - 1].p_W;
    const Vec3& b = path[i].p_W;
    const int n = counts[i];
    // Points on the segment into path[i] belong to the stage that produced that segment.
    const Stage stage = segmentStage(path[i - 1], path[i]);
    for (int k = 1; k < n; ++k) out.push_back({a + (b - a) * (double(k) / n), stage, true});
    out.push_back(path[i]);
  }
  return out;
}

std::vector<Waypoint> shortcutGreedy(const CollisionWorld& world, const std::vector<Waypoint>& path, double radius,
                                     const StopCondition* stop, size_t stride) {
  if (path.size() < 3) return path;
  std::vector<Waypoint> out{path.front()};
  const size_t last = path.size() - 1;
  size_t i = 0;
  while (i < last) {
    if (stop && stop->expired()) {
      // Out of time: keep the rest of the (free) input path as it is.
      out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(i) + 1, path.end());
      return out;
    }
    // The furthest later point seen from path[i]; the next point always qualifies (the segment to
    // it is part of the input path, which the caller guarantees free).
    size_t j = last;
    auto sees = [&](size_t k) { return world.isSegmentFree(path[i].p_W, path[k].p_W, radius); };
    if (stride > 1) {
      while (j > i + stride && !sees(j)) j -= stride;
      if (j > i + stride || sees(j)) {
        // path[j] is visible: the furthest visible point before the strided one after it.
        size_t k = std::min(last, j + stride - 1);
        while (k > j && !sees(k)) --k;
        out.push_back(path[k]);
        i = k;
        continue;
      }
      if (j > i + 1) --j;  // path[j] was just seen to be hidden
    }
    while (j > i + 1 && !sees(j)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

std::vector<Waypoint> shortcutPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                   const PathProcessingConfig& cfg, const StopCondition* stop) {
  validate(cfg);
  if (path.size() < 3) return path;
  const double radius = safety_radius + cfg.clearance_margin;
  // The first round's input may be much denser than densify_spacing (an IAPF walk in 0.2 m
  // steps): its scans stride over points to about that spacing (paper-complex, post
  // 34 -> 28 us per path, mean length 45.81 -> 45.87 m, 200 seeds).
  const std::vector<Waypoint> dense = resamplePath(path, cfg.densify_spacing);
  const double mean_step = pathLength(dense) / static_cast<double>(dense.size() - 1);
  const double ratio = mean_step > 0.0 ? std::floor(cfg.densify_spacing / mean_step) : 1.0;
  const size_t stride = static_cast<size_t>(std::clamp(ratio, 1.0, 64.0));
  std::vector<Waypoint> out = shortcutGreedy(world, dense, radius, stop, stride);
  // Repeated rounds: the points of a round's result that lie on its new segments let the next
  // round cut the corners further (each round only shortens; stop when it no longer does).
  // Rounds alternate direction: a forward pass leaves each corner on the tangent from the point
  // before it, the backward pass then slides it along that tangent to where the point after it
  // sees it (around a single obstacle: the apex of the two tangents, in two rounds).
  // The rounds stop at the first that does not shorten (waiting for a second idle
  // round in the other direction cost ~2.5 us per paper-complex path and won 0.1 mm on average).
  double length = pathLength(out);
  int idle = 0;
  for (int round = 1; round < cfg.shortcut_rounds && out.size() > 2 && idle < 1; ++round) {
    if (stop && stop->expired()) return out;
    std::vector<Waypoint> next = resamplePath(out, cfg.densify_spacing);
    if (round % 2) std::reverse(next.begin(), next.end());
    next = shortcutGreedy(world, next, radius, stop);
    if (round % 2) std::reverse(next.begin(), next.end());
    const double next_length = pathLength(next);
    idle = length - next_length < 1e-6 * length ? idle + 1 : 0;
    out = std::move(next);
    length = next_length;
  }
  if (cfg.relax_iterations > 0 && out.size() > 2 && !(stop && stop->expired())) {
    // Relaxation moves points off the input path, so every segment it creates is checked; the
    // segments of `out` it starts from are either checked shortcuts or pieces of the input path.
    out = resamplePath(out, cfg.densify_spacing);
    relax(world, out, radius, cfg.relax_iterations, stop);
    // Drop the points the relaxation left redundant: one pass, a point goes when the last kept
    // point sees the next one (O(n) short checks, where a greedy pass would scan to the end).
    // A point on the segment from the last kept point to the next one goes unchecked (the
    // straight runs the relaxation left): that segment is the last kept point's segment to it,
    // free (checked when the points before it went, or a path segment), joined to the path's
    // next segment.
    std::vector<Waypoint> kept{out.front()};
    for (size_t k = 1; k + 1 < out.size(); ++k)
      if (!onSegment(kept.back().p_W, out[k].p_W, out[k + 1].p_W) &&
          !world.isSegmentFree(kept.back().p_W, out[k + 1].p_W, radius))
        kept.push_back(out[k]);
    kept.push_back(out.back());
    out = std::move(kept);
  }
  return out;
}

std::vector<Waypoint> smoothPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                 const PathProcessingConfig& cfg, const StopCondition* stop) {
  validate(cfg);
  const double radius = safety_radius + cfg.clearance_margin;
  std::vector<Waypoint> cur = path;
  for (int round = 0; round < cfg.smooth_iterations && cur.size() >= 3; ++round) {
    if (stop && stop->expired()) break;
    std::vector<Waypoint> next{cur.front()};
    bool changed = false;
    for (size_t k = 1; k + 1 < cur.size(); ++k) {
      // `next.back()` is where the path arrives from (a cut point of the previous corner, which lies
      // on the segment cur[k-1]-cur[k], so the piece from it to cur[k] is still part of the path).
      const Vec3& a = cur[k - 1].p_W;
      const Vec3& p = cur[k].p_W;
      const Vec3& b = cur[k + 1].p_W;
      if (turningAngle(a, p, b) > cfg.min_corner_angle) {
        // Cut at a quarter of each neighbouring segment, but never past the previous cut (which sits
        // a quarter along the shared segment from the other end).
        const Vec3 p1 = p + 0.25 * (a - p);
        const Vec3 p2 = p + 0.25 * (b - p);
        if (world.isSegmentFree(p1, p2, radius)) {
          next.push_back({p1, segmentStage(cur[k - 1], cur[k]), true});
          next.push_back({p2, segmentStage(cur[k], cur[k + 1]), true});
          changed = true;
          continue;
        }
      }
      next.push_back(cur[k]);
    }
    next.push_back(cur.back());
    cur = std::move(next);
    if (!changed) break;
  }
  return cur;
}

std::vector<Waypoint> processPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                  const PathProcessingConfig& cfg, const StopCondition* stop) {
  std::vector<Waypoint> out = path;
  if (cfg.shortcut) out = shortcutPath(world, out, safety_radius, cfg, stop);
  if (cfg.smooth) out = smoothPath(world, out, safety_radius, cfg, stop);
  return out;
}

// pathProcessingFor: factory.cpp, over the planner table.

ProcessedPlanner::ProcessedPlanner(std::unique_ptr<Planner> inner, const PathProcessingConfig& cfg)
    : inner_(std::move(inner)), cfg_(cfg) {
  if (!inner_) throw std::invalid_argument("ProcessedPlanner: no planner to wrap");
  validate(cfg_);
}

PlanResult ProcessedPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  if (!cfg_.shortcut && !cfg_.smooth) return inner_->solve(problem, stop);
  // The inner path is replaced below: its clearance would be computed for nothing.
  PlanningProblem inner = problem;
  inner.report_min_clearance = false;
  PlanResult r = inner_->solve(inner, stop);
  if (r.path.size() < 3) {
    detail::finishResult(problem, r);
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  r.path = processPath(*problem.collision, r.path, problem.safety_radius, cfg_, &stop);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.stats.stage_times.push_back({"post", s});
  r.stats.total_seconds += s;
  detail::finishResult(problem, r);
  return r;
}

}  // namespace gapf::planning
