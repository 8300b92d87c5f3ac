#pragma once
// One contract for every planner: solve(problem, stop) -> result (after OMPL's
// ob::Planner::solve(ptc)). Planners throw only for setup errors and misuse; every outcome of a
// search, including failure, is a PlanStatus in the result.
#include "gapf/common/frames.hpp"
#include "gapf/planning/world_interfaces.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace gapf::planning {

enum class PlanStatus {
  Exact,          // the path ends at the goal
  Timeout,        // the stop condition fired first; the path is the best so far
  InvalidStart,   // start out of bounds or closer than the safety radius to an obstacle
  InvalidGoal,    // goal out of bounds or closer than the safety radius to an obstacle
  LocalMinimum,   // a potential-field planner got stuck and had no way out
  Infeasible      // the search space was exhausted without reaching the goal
};
std::string_view toString(PlanStatus s);
inline bool isSuccess(PlanStatus s) { return s == PlanStatus::Exact; }

// Which stage produced a waypoint (path.json names these). `Shortcut` is kept for documents and
// callers that name it; post-processing no longer assigns it: it keeps the stage and sets
// Waypoint::shortcut instead.
enum class Stage { Start, Rrt, Irrt, Apf, Iapf, SubGoal, Goal, Shortcut };
std::string_view toString(Stage s);

struct Waypoint {
  Vec3 p_W = Vec3::Zero();
  Stage stage = Stage::Start;  // the stage whose path this point lies on (or replaces)
  bool shortcut = false;       // created or moved by post-processing (path_processing.hpp)
};

// The UAV safety radius when none is given (scenarios, gapf run, path documents): the one default.
inline constexpr double kDefaultSafetyRadiusM = 0.3;

struct PlanningProblem {
  PlanningProblem() = default;
  PlanningProblem(const CollisionWorld* collision_world, const ThreatField* threat_field, const Vec3& start = Vec3::Zero(),
                  const Vec3& goal = Vec3::Zero(), double radius = kDefaultSafetyRadiusM, std::uint64_t random_seed = 1)
      : collision(collision_world), threats(threat_field), start_W(start), goal_W(goal), safety_radius(radius),
        seed(random_seed) {}
  // Two pointers to Worlds of one type (PrimitiveWorld, VoxelWorld): when they are one object,
  // the usual case, it is also `world`.
  template <class W, std::enable_if_t<std::is_base_of_v<World, W>, int> = 0>
  PlanningProblem(const W* collision_world, const W* threat_field, const Vec3& start = Vec3::Zero(),
                  const Vec3& goal = Vec3::Zero(), double radius = kDefaultSafetyRadiusM, std::uint64_t random_seed = 1)
      : PlanningProblem(static_cast<const CollisionWorld*>(collision_world), static_cast<const ThreatField*>(threat_field),
                        start, goal, radius, random_seed) {
    if (collision_world == threat_field) world = collision_world;
  }

  // Not owned; must outlive solve(). Every planner needs `collision`; the potential-field ones
  // (APF, IAPF, IRRT, G-APF, APF-PSO, ...) also `threats`. One World is often both.
  const CollisionWorld* collision = nullptr;
  const ThreatField* threats = nullptr;
  // Both of them when they are one World: planners then query it directly, not through a layer
  // that forwards each query to its interface (detail::ProblemWorld). Only a shortcut: ignored
  // unless it is exactly `collision` and `threats`.
  const World* world = nullptr;
  Vec3 start_W = Vec3::Zero();
  Vec3 goal_W = Vec3::Zero();
  double safety_radius = kDefaultSafetyRadiusM;  // [m] no path point or segment comes closer to a surface
  std::uint64_t seed = 1;      // every random choice of a planner derives from this
  // Fill PlanResult::min_clearance. A caller that replaces the path (ProcessedPlanner) turns it
  // off for the planner it wraps: the raw path's clearance would be computed for nothing.
  bool report_min_clearance = true;
};

// When a planner must stop: an iteration cap, a deadline and any number of external cancel flags,
// whichever fires first. Every planner checks it in its main loop, and post-processing between
// its rounds. What one "iteration" is, per planner, is documented in planning/README.md.
class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;
  StopCondition() = default;
  // A deadline `budget` from now. A budget beyond what the clock can represent (inf, 1e10 s)
  // means no deadline; zero, negative or NaN budgets are already expired (the CLI and scenario
  // reader reject them before this).
  static StopCondition after(std::chrono::duration<double> budget,
                             std::uint64_t max_iterations = std::numeric_limits<std::uint64_t>::max());
  static StopCondition iterations(std::uint64_t max_iterations);
  // Stops once `*flag` is true (set from another thread or a signal handler). Not owned: the
  // flag must outlive every solve() that uses this condition.
  static StopCondition cancelledBy(const std::atomic<bool>* flag);

  // Both conditions: stops as soon as either would (earliest deadline, smallest cap, every flag).
  StopCondition operator&&(const StopCondition& other) const;
  StopCondition withCancelFlag(const std::atomic<bool>* flag) const { return *this && cancelledBy(flag); }

  // Cheap: the cap on every call; the clock and the flags only when iteration % 64 == 0.
  bool shouldStop(std::uint64_t iteration) const;
  // The deadline or a flag, now (for loops that have no iteration counter, e.g. post-processing).
  bool expired() const;
  std::uint64_t maxIterations() const { return max_iterations_; }
  Clock::time_point deadline() const { return deadline_; }
  bool hasDeadline() const { return deadline_ != Clock::time_point::max(); }

 private:
  Clock::time_point deadline_ = Clock::time_point::max();
  std::uint64_t max_iterations_ = std::numeric_limits<std::uint64_t>::max();
  std::vector<const std::atomic<bool>*> cancel_flags_;
};

struct StageTime {
  std::string stage;  // "irrt", "iapf", ...
  double seconds = 0.0;
};

struct SearchTree {
  std::vector<Vec3> nodes_W;
  std::vector<int> parent;  // -1 for the root
};

struct PlanStatistics {
  std::uint64_t iterations = 0;
  std::uint64_t local_minimum_escapes = 0;   // sub-goal switches (G-APF)
  // Steps taken along an Eq. 13 blend whose turn exceeded angle_small (m = m_medium or m_large);
  // the small-angle blends (m_small) and blends replaced by the plain force step are not counted.
  std::uint64_t direction_corrections = 0;
  std::uint64_t rejected_samples = 0;        // IRRT potential-test rejections
  // G-APF: the local stage failed and the path was finished along the global path (SPEC
  // "Sub-goals"); the metres that came from each stage are metresByStage(path).
  bool fallback_used = false;
  std::uint64_t global_candidates = 0;       // G-APF global stage: candidate global paths compared
  std::vector<StageTime> stage_times;
  double total_seconds = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::Infeasible;
  std::vector<Waypoint> path;     // start first; for failures the best partial path
  double length = 0.0;            // [m] polyline length of `path`
  double min_clearance = 0.0;     // [m] smallest surface distance along `path` (pathClearance)
  PlanStatistics stats;
  SearchTree tree;                // RRT-family trees, for plots; empty otherwise
  std::string message;            // human-readable detail for non-Exact results
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  // Thread-compatible: one solve() at a time per instance; different instances may run in
  // parallel on the same world.
  virtual PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) = 0;
};

// Helpers shared by planners.
double pathLength(const std::vector<Waypoint>& path);
// The stage a segment from -> to belongs to: the stage of its end point, except that the segment
// into the goal belongs to the stage of the point before it (which produced the step in).
inline Stage segmentStage(const Waypoint& from, const Waypoint& to) {
  return to.stage == Stage::Goal && from.stage != Stage::Start ? from.stage : to.stage;
}
// Metres of the path per stage: each segment counts for the stage of the waypoint it ends at (the
// goal's segment for the stage of the waypoint before it, which produced the step in).
std::vector<std::pair<Stage, double>> metresByStage(const std::vector<Waypoint>& path);
// Smallest surface distance along the polyline (+infinity without obstacles, 0 for no path):
// CollisionWorld::segmentClearance per segment, so exact in a PrimitiveWorld (`spacing` unused)
// and in other worlds sampled at <= `spacing` metres, at most about spacing / 2 above the true
// minimum.
double pathClearance(const CollisionWorld& world, const std::vector<Waypoint>& path, double spacing = 0.05);

}  // namespace gapf::planning
