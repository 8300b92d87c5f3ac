#include "apf_stepper.hpp"

#include "potential_near.hpp"

#include <algorithm>
#include <cmath>

namespace gapf::planning::detail {

double angleBetween(const Vec3& a, const Vec3& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 0.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

namespace {
constexpr double kPi = 3.141592653589793;
// cos(angle) for a threshold in [0, pi], where acos is decreasing; NaN (always undecided) otherwise.
double thresholdCosine(double angle) { return angle >= 0.0 && angle <= kPi ? std::cos(angle) : std::nan(""); }
}  // namespace

bool angleAbove(double cos_da, double angle, double cos_angle) {
  // acos is accurate to an ulp or so, and |d acos / dc| >= 1: a cosine 1e-12 from the threshold's
  // is on the same side as its acos. Only the band between (or a NaN threshold) takes the acos.
  if (cos_da < cos_angle - 1e-12) return true;
  if (cos_da > cos_angle + 1e-12) return false;
  return std::acos(cos_da) > angle;
}

PlanStatus statusOf(WalkEnd end) {
  return end == WalkEnd::ReachedGoal ? PlanStatus::Exact : end == WalkEnd::Stopped ? PlanStatus::Timeout : PlanStatus::LocalMinimum;
}

const char* messageOf(WalkEnd end) {
  switch (end) {
    case WalkEnd::ReachedGoal: return "";
    case WalkEnd::Stopped: return "stop condition reached before the goal";
    case WalkEnd::StepCap: return "step cap reached without reaching the goal";
    case WalkEnd::ZeroForce: return "local minimum: the total force vanished";
    case WalkEnd::Blocked: return "local minimum: no step keeps the safety radius";
    case WalkEnd::Stalled: return "local minimum: no net progress over the stall window";
  }
  return "";
}

ApfStepper::ApfStepper(const World& world, const ApfConfig& cfg, double safety_radius, const Vec3& start)
    : world_(world), cfg_(cfg), radius_(safety_radius),
      // Only an exact near set (PrimitiveWorld's: every obstacle within range, exact surface
      // distances) can be reused; the voxel world's comes from a bounded distance transform.
      exact_near_set_(world.exactNearSet()),
      cos_angle_small_(thresholdCosine(cfg.angle_small)), cos_angle_large_(thresholdCosine(cfg.angle_large)) {
  // A walk takes a few hundred steps (about 300 on paper-complex): no regrowth on the way.
  path_.reserve(1024);
  target_distance_.reserve(1024);
  path_.push_back({start, Stage::Start});
  target_distance_.push_back(std::numeric_limits<double>::infinity());
}

Vec3 ApfStepper::directionWeighted(const Vec3& force_dir, double target_distance, bool& corrected) const {
  corrected = false;
  // Ours: near the target the (0.9, 0.1) blend's turning circle (~2 m at L = 0.2 m) would make
  // the walker orbit it, so Eq. 13 is switched off within weighting_off_within.
  if (!cfg_.direction_weighting || prev_dir_.isZero() || target_distance <= cfg_.weighting_off_within) return force_dir;
  // The angle da between the headings (angleBetween's), compared with the thresholds through its
  // cosine: the same decisions without an acos per step (angleAbove).
  const double na = prev_dir_.norm(), nb = force_dir.norm();
  const double cos_da = na == 0.0 || nb == 0.0 ? 1.0 : std::clamp(prev_dir_.dot(force_dir) / (na * nb), -1.0, 1.0);
  const bool above_small = angleAbove(cos_da, cfg_.angle_small, cos_angle_small_);
  double m = cfg_.m_small;  // Eq. 13: (m, m') = (0.5, 0.5) when da <= pi/6
  if (angleAbove(cos_da, cfg_.angle_large, cos_angle_large_)) {
    m = cfg_.m_large;
  } else if (above_small) {
    m = cfg_.m_medium;
  }
  const Vec3 blended = m * prev_dir_ + (1.0 - m) * force_dir;
  if (blended.norm() < 1e-9) return force_dir;  // exactly opposite headings: keep the force
  corrected = above_small;
  return blended.normalized();
}

namespace {
// [m] a superset query reaches this much further and serves every step within this of its centre
// (5 steps of 0.2 m): one BVH traversal instead of five, the same near sets.
constexpr double kNearReuse = 1.0;
}  // namespace

double ApfStepper::nearSet(const Vec3& x) {
  const double range = world_.maxThreatDistance() + radius_;
  double from_centre = (x - near_centre_).norm();
  if (!(from_centre <= kNearReuse)) {
    // 1e-6 beyond the triangle inequality's bound, so rounding never drops an obstacle at the edge.
    world_.nearObstacles(x, range + kNearReuse + 1e-6, scratch_);
    near_superset_.clear();
    near_superset_distance_.clear();
    near_superset_threat_.clear();
    for (const NearObstacle& o : scratch_) {
      near_superset_.push_back(o.index);
      near_superset_distance_.push_back(o.distance);
      near_superset_threat_.push_back(o.threat_distance);
    }
    near_centre_ = x;
    from_centre = 0.0;
  }
  // What nearObstacles(x, range) lists, less the obstacles that cannot push: the same exact
  // distances, in index order. The signed surface distance is 1-Lipschitz, so an obstacle farther
  // than range + |x - centre| from the centre is out of range at x: skipped without its distance
  // (1e-9 above every rounding). One that the same bound puts beyond its own threat distance (+ the
  // safety radius) exerts no force (Eq. 8) and is left out too; the smallest such bound is
  // returned, so that step()'s clearance margin stays a true lower bound. The force is the same sum.
  scratch_.clear();
  double unlisted = range;
  const double out_of_range = range + from_centre + 1e-9;
  for (size_t k = 0; k < near_superset_.size(); ++k) {
    const double at_centre = near_superset_distance_[k];
    if (at_centre > out_of_range) continue;
    const int i = near_superset_[k];
    if (at_centre > near_superset_threat_[k] + radius_ + 1e-9 + from_centre) {
      unlisted = std::min(unlisted, at_centre - from_centre - 1e-9);
      continue;
    }
    const NearObstacle seen = world_.nearObstacle(i, x);
    if (seen.distance <= range) scratch_.push_back(seen);
  }
  return unlisted;
}

StepOutcome ApfStepper::step(const Vec3& goal, Stage stage) {
  const Vec3 x = position();
  const double d_goal = (goal - x).norm();
  if (d_goal <= cfg_.step && safe(x, goal)) {
    path_.push_back({goal, stage});
    target_distance_.push_back(0.0);
    return StepOutcome::ReachedGoal;
  }
  ForceField field;
  double unlisted = world_.maxThreatDistance() + radius_;  // no unlisted obstacle is nearer than this
  if (exact_near_set_) {
    unlisted = nearSet(x);
    field = forceFromNear(x, goal, radius_, cfg_.potential, scratch_);
  } else {
    field = totalForce(world_, x, goal, radius_, cfg_.potential, scratch_);
  }
  const Vec3 force = field.total();
  const double magnitude = force.norm();
  if (!(magnitude > cfg_.min_force)) return StepOutcome::ZeroForce;
  const Vec3 force_dir = force / magnitude;

  // The force's near set bounds the clearance around x: no obstacle is nearer than the nearest
  // listed one, nor than the unlisted ones' bound. A step shorter than that margin is free without
  // a segment query (1-Lipschitz distance); otherwise the exact check decides, so answers are the same.
  double near_clearance = unlisted;
  for (const NearObstacle& o : scratch_) near_clearance = std::min(near_clearance, o.distance);
  const Aabb box = world_.bounds();
  auto safeStep = [&](const Vec3& to) {
    if (exact_near_set_ && near_clearance - (to - x).norm() > radius_ + 1e-9 && box.contains(x) && box.contains(to))
      return true;
    return safe(x, to);
  };
  bool corrected = false;
  // Ours: a step that would leave the bounds is clamped onto them (the bounds are no obstacle, but
  // nothing outside them is free).
  auto advance = [&](const Vec3& d) { return Vec3((x + cfg_.step * d).cwiseMax(box.min).cwiseMin(box.max)); };
  Vec3 dir = directionWeighted(force_dir, d_goal, corrected);
  Vec3 next = advance(dir);
  if (!safeStep(next)) {
    // A weighted step that would breach the safety radius is replaced by the plain force step.
    corrected = false;
    dir = force_dir;
    next = advance(dir);
  }
  if (!safeStep(next)) {
    // Ours: slide along the nearest surface (drop the component into it) before giving up, so a
    // fixed step length cannot carry the UAV through the safety radius.
    world_.nearObstacles(x, cfg_.step + radius_ + 1.0, scratch_);
    const auto nearest = std::min_element(scratch_.begin(), scratch_.end(),
                                          [](const NearObstacle& a, const NearObstacle& b) { return a.distance < b.distance; });
    if (nearest == scratch_.end()) return StepOutcome::Blocked;
    const Vec3 n = nearest->direction;
    Vec3 tangent = dir - std::min(0.0, dir.dot(n)) * n;
    if (tangent.norm() < 1e-9) return StepOutcome::Blocked;
    dir = tangent.normalized();
    next = advance(dir);
    if (!safe(x, next)) return StepOutcome::Blocked;
  }
  if ((next - x).norm() < 1e-9) return StepOutcome::Blocked;  // pinned against the bounds
  if (corrected) ++corrections_;
  prev_dir_ = (next - x).normalized();
  path_.push_back({next, stage});
  target_distance_.push_back((goal - next).norm());
  return StepOutcome::Moved;
}

WalkEnd ApfStepper::walk(const Vec3& goal, Stage stage, std::uint64_t max_steps, const StopCondition& stop,
                         std::uint64_t& iteration) {
  for (std::uint64_t steps = 0;; ++steps, ++iteration) {
    if (stop.shouldStop(iteration)) return WalkEnd::Stopped;
    if (steps >= max_steps) return WalkEnd::StepCap;
    switch (step(goal, stage)) {
      case StepOutcome::ReachedGoal: return WalkEnd::ReachedGoal;
      case StepOutcome::ZeroForce: return WalkEnd::ZeroForce;
      case StepOutcome::Blocked: return WalkEnd::Blocked;
      case StepOutcome::Moved: break;
    }
    if (stalled()) return WalkEnd::Stalled;
  }
}

void ApfStepper::walkStraight(const Vec3& target, Stage stage) {
  const Vec3 from = position();
  const double length = (target - from).norm();
  // The points only subdivide a free straight segment, so fewer of them give the same polyline.
  // Capped like the guide's resampling (a huge flight must not overflow the int), and so that the
  // whole path stays under kMaxPathPoints: the fallback along a guide across a 1e11 m box must
  // not exhaust memory (it did, at 13 GB, before this cap).
  // 2e5 points are a 40 km walk at 0.2 m: past that the points only thin out, the polyline stays
  // the same, and building and post-processing a million of them took the 1e11 m case 1.2 s past
  // its deadline under the sanitizers.
  constexpr double kMaxPathPoints = 2e5;
  const double room = std::max(1.0, kMaxPathPoints - static_cast<double>(path_.size()));
  const double count = std::ceil(length / cfg_.step);
  const int n = static_cast<int>(std::clamp(count, 1.0, std::min(1e5, room)));
  for (int k = 1; k <= n; ++k) path_.push_back({from + (target - from) * (double(k) / n), stage});
  target_distance_.resize(path_.size(), std::numeric_limits<double>::infinity());
  prev_dir_ = Vec3::Zero();
  resetStallWindow();
}

void ApfStepper::truncate(size_t n) {
  path_.resize(std::max<size_t>(1, std::min(n, path_.size())));
  target_distance_.resize(path_.size());
  prev_dir_ = Vec3::Zero();
  resetStallWindow();
}

bool ApfStepper::stalled() const {
  const size_t n = path_.size() - 1;
  const size_t window = static_cast<size_t>(std::max(1, cfg_.stall_window));
  if (n < window_start_ + window) return false;
  const double expected = cfg_.stall_fraction * static_cast<double>(window) * cfg_.step;
  const double moved = (path_[n].p_W - path_[n - window].p_W).norm();
  if (moved < expected) return true;
  // Closest approach to the target before the window vs. within it.
  const size_t split_index = n - window + 1;
  const auto split = target_distance_.begin() + static_cast<std::ptrdiff_t>(split_index);
  if (before_start_ != window_start_ || before_end_ > split_index) {
    before_start_ = before_end_ = window_start_;
    before_min_ = std::numeric_limits<double>::infinity();
  }
  for (; before_end_ < split_index; ++before_end_) before_min_ = std::min(before_min_, target_distance_[before_end_]);
  const double before = before_min_;
  if (!std::isfinite(before)) return false;
  // Stalled when before - min(window) < expected. Rounded subtraction is monotone, so that is
  // before - w < expected for every w in the window: scanned from the newest point, which on a
  // walk that progresses is the nearest and ends the scan at once.
  for (auto it = target_distance_.end(); it != split;)
    if (!(before - *--it < expected)) return false;
  return true;
}

}  // namespace gapf::planning::detail
