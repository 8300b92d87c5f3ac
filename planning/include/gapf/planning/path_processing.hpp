#pragma once
// Path post-processing: shortcutting against the world and clearance-keeping smoothing, an option
// of every planner (PathProcessingConfig in config.hpp; on in G-APF's default).
//
// Every step keeps the path's endpoints and only ever makes it shorter. Every segment it creates
// is checked with CollisionWorld::isSegmentFree at safety radius + clearance_margin; pieces of the original
// segments are kept as they are (the planner already checked them). Provenance survives: a point
// it creates on (or moves off) a segment keeps the stage of that segment's end point and gets
// Waypoint::shortcut = true; original waypoints that survive untouched keep their stage and flag. With a StopCondition, each step
// checks StopCondition::expired() between its rounds (and the greedy pass between its points) and
// returns what it has, which is always a valid, collision-free path.
//
//  1. shortcut: resample at densify_spacing (so that shortcuts may start and end mid-segment), then
//     greedy furthest-visible shortcutting (from each kept point, the furthest later point it
//     sees), repeated up to shortcut_rounds times on the resampled result, alternately backwards
//     and forwards, while it gets shorter (the points on a round's new segments let the next cut
//     its corners further; around one obstacle it reaches the apex of the two tangents), then
//     relax_iterations sweeps of elastic relaxation (each interior point moves towards
//     the midpoint of its neighbours, by 1, 1/2 or 1/4 of the way, when both new segments are free:
//     |a-p|+|p-b| is convex in p, so each move shortens the path; in a PrimitiveWorld the two
//     segments are decided exactly against the obstacles near the point), then one pass that
//     drops each point the relaxation made redundant (the last kept point sees the next one; a
//     point on that segment goes without a check).
//  2. smooth: smooth_iterations rounds of Chaikin corner cutting: a corner p between a and b that
//     turns by more than min_corner_angle becomes p + (a-p)/4, p + (b-p)/4 when the cut segment
//     is free. A corner wrapped tightly around an obstacle cannot be cut, so smoothing never trades
//     clearance for curvature.
#include "gapf/planning/config.hpp"
#include "gapf/planning/planner.hpp"

#include <memory>
#include <string>
#include <vector>

namespace gapf::planning {

// Greedy furthest-visible shortcut of the (already resampled) polyline. With stride > 1 the scan
// back from the end tests every stride-th point, then the points up to the next strided one
// after the first visible: on a densely sampled path (an IAPF walk, 0.2 m steps) a visible point
// between two blocked strided ones can be missed, for stride times fewer checks.
std::vector<Waypoint> shortcutGreedy(const CollisionWorld& world, const std::vector<Waypoint>& path, double radius,
                                     const StopCondition* stop = nullptr, size_t stride = 1);
// Step 1 above (resample, greedy, relax, greedy).
std::vector<Waypoint> shortcutPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                   const PathProcessingConfig& cfg, const StopCondition* stop = nullptr);
// Step 2 above.
std::vector<Waypoint> smoothPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                 const PathProcessingConfig& cfg, const StopCondition* stop = nullptr);
// Both, as enabled in cfg.
std::vector<Waypoint> processPath(const CollisionWorld& world, const std::vector<Waypoint>& path, double safety_radius,
                                  const PathProcessingConfig& cfg, const StopCondition* stop = nullptr);
// The polyline resampled so that no segment is longer than `spacing` (new points: the stage of the
// segment's end point, shortcut = true).
std::vector<Waypoint> resamplePath(const std::vector<Waypoint>& path, double spacing);
// The pieces resamplePath (and G-APF's sub-goal guide) cut a segment of `length` into: ceil(length
// / spacing), at least 1, capped at 1e5 so that a huge free segment (a straight line across a
// 1e12 m box) neither overflows the int nor exhausts memory; such a segment is just coarser.
int resampleCount(double length, double spacing);

// The post-processing configured for a factory planner name ("gapf", "apf_pso", ...).
const PathProcessingConfig& pathProcessingFor(const std::string& planner, const PathProcessingConfigs& configs);
PathProcessingConfig& pathProcessingFor(const std::string& planner, PathProcessingConfigs& configs);

// The decorator the factory wraps around a planner whose post-processing is enabled: the inner
// planner's code is untouched; the processing time is added to the result as stage "post" and
// to total_seconds. Results without a path (invalid start/goal) pass through unchanged. The stop
// condition of solve() bounds the processing too: past it, the path processed so far is returned.
class ProcessedPlanner final : public Planner {
 public:
  ProcessedPlanner(std::unique_ptr<Planner> inner, const PathProcessingConfig& cfg);
  std::string name() const override { return inner_->name(); }
  PlanResult solve(const PlanningProblem& problem, const StopCondition& stop) override;

 private:
  std::unique_ptr<Planner> inner_;
  PathProcessingConfig cfg_;
};

}  // namespace gapf::planning
