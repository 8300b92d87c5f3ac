#pragma once
// Internal: one potential-field walker shared by APF, IAPF and G-APF's local stage.
#include "gapf/planning/config.hpp"
#include "gapf/planning/planner.hpp"
#include "gapf/planning/potential.hpp"

#include <limits>
#include <vector>

namespace gapf::planning::detail {

enum class StepOutcome { Moved, ReachedGoal, ZeroForce, Blocked };
// How ApfStepper::walk ended: at the goal, by the stop condition, at the step cap, or at one of
// the three local minima (the force vanished, no step keeps the safety radius, a stall).
enum class WalkEnd { ReachedGoal, Stopped, StepCap, ZeroForce, Blocked, Stalled };
// Exact, Timeout, or LocalMinimum (the step cap and the local minima).
PlanStatus statusOf(WalkEnd end);
// The result message for it ("" at the goal).
const char* messageOf(WalkEnd end);

class ApfStepper {
 public:
  ApfStepper(const World& world, const ApfConfig& cfg, double safety_radius, const Vec3& start);

  // One CalLocation step (Alg. 3) towards `goal`, recorded with `stage`. Steps onto the goal
  // itself when it is within one step and the segment is free.
  StepOutcome step(const Vec3& goal, Stage stage);
  // The APF walk of ApfPlanner (and of each APF-PSO particle): steps towards `goal` until one of
  // the ends of WalkEnd. Takes at most `max_steps` steps; `iteration` counts on by one a step and
  // is what the stop condition sees.
  WalkEnd walk(const Vec3& goal, Stage stage, std::uint64_t max_steps, const StopCondition& stop, std::uint64_t& iteration);

  // True when, over the last stall_window steps, the walker moved less than stall_fraction of
  // the possible displacement (oscillation, creeping) or came no closer to its target by that
  // much (orbiting): a local minimum (SPEC: Alg. 3's F = 0 test never fires in floating point).
  bool stalled() const;
  // Appends points every `step` along a segment already known to be free (G-APF's fallback
  // escape along the global path), and forgets the heading.
  void walkStraight(const Vec3& target, Stage stage);
  // Cuts the path back to its first `n` points (dropping a dead end).
  void truncate(size_t n);

  // Forget the stall history (after switching goals). stalled() reads target_distance_ only from
  // window_start_ on, so only that last entry is reset: O(1), not O(path) at every sub-goal move.
  void resetStallWindow() {
    window_start_ = path_.size() - 1;
    before_start_ = static_cast<size_t>(-1);
    target_distance_.resize(path_.size());
    target_distance_.back() = std::numeric_limits<double>::infinity();
  }

  const std::vector<Waypoint>& path() const { return path_; }
  std::vector<Waypoint>& path() { return path_; }
  std::uint64_t directionCorrections() const { return corrections_; }
  const Vec3& position() const { return path_.back().p_W; }

 private:
  bool safe(const Vec3& a, const Vec3& b) const { return world_.isSegmentFree(a, b, radius_); }
  // Eq. 13: blend the previous heading w_n with the new force direction w_{n+1}.
  Vec3 directionWeighted(const Vec3& force_dir, double target_distance, bool& corrected) const;

  const World& world_;
  ApfConfig cfg_;
  double radius_;
  bool exact_near_set_;  // nearObstacles lists every obstacle in range (a step inside it needs no check)
  std::vector<Waypoint> path_;
  Vec3 prev_dir_ = Vec3::Zero();
  std::vector<NearObstacle> scratch_;
  // Exact near sets only: the obstacles within query range + kNearReuse of near_centre_, a
  // superset of every near set within kNearReuse of it (triangle inequality), so steps there need
  // no BVH query.
  std::vector<int> near_superset_;
  std::vector<double> near_superset_distance_;  // each one's surface distance from near_centre_
  std::vector<double> near_superset_threat_;    // and threat distance (Eq. 7)
  Vec3 near_centre_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  // Fills scratch_ with the obstacles that can push at x; returns a lower bound on the distance
  // to every obstacle it did not list.
  double nearSet(const Vec3& x);
  double cos_angle_small_, cos_angle_large_;  // Eq. 13's thresholds as cosines (angleAbove)
  std::uint64_t corrections_ = 0;
  size_t window_start_ = 0;
  // stalled()'s closest approach before the window, kept up to date instead of rescanned at every
  // step: the minimum of target_distance_[before_start_, before_end_).
  mutable size_t before_start_ = static_cast<size_t>(-1);
  mutable size_t before_end_ = 0;
  mutable double before_min_ = 0.0;
  // Distance to the step's target after each path point (infinity before the window start).
  std::vector<double> target_distance_;
};

// Angle between two non-zero vectors, in [0, pi].
double angleBetween(const Vec3& a, const Vec3& b);
// acos(cos_da) > angle, decided from the cosines where they are clearly apart (cos_angle =
// cos(angle), or NaN to always take the acos); cos_da in [-1, 1].
bool angleAbove(double cos_da, double angle, double cos_angle);

}  // namespace gapf::planning::detail
