#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/planning/potential.hpp"
#include "gapf/planning/nearest_index.hpp"
#include "random.hpp"

#include <limits>
#include <stdexcept>

namespace gapf::planning {

RrtPlanner::RrtPlanner(std::string name, const RrtConfig& cfg) : name_(std::move(name)), cfg_(cfg) {
  validateParams(cfg_, name_);  // the ranges declared in params.cpp
}

PlanResult RrtPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  return detail::solveTimed(problem, name_, [&](const World& world) { return grow(problem, world, stop); });
}

PlanResult RrtPlanner::grow(const PlanningProblem& problem, const World& world, const StopCondition& stop) const {
  const Aabb box = detail::samplingBounds(world.bounds());
  const Vec3& goal = problem.goal_W;
  const double radius = problem.safety_radius;
  const Stage stage = cfg_.potential_guided ? Stage::Irrt : Stage::Rrt;

  detail::Random rng(problem.seed);
  detail::NearestIndex grid;
  std::vector<NearObstacle> scratch;
  PlanResult result;
  SearchTree& tree = result.tree;
  tree.nodes_W.push_back(problem.start_W);
  tree.parent.push_back(-1);
  grid.insert(0, problem.start_W);

  auto potential = [&](const Vec3& p) { return totalPotential(world, p, goal, radius, cfg_.potential, scratch); };
  double u_new = cfg_.potential_guided ? potential(problem.start_W) : 0.0;  // U(X_new), Alg. 2
  int failures = 0;  // consecutive iterations without a new node
  int closest = 0;
  double closest_d = (problem.start_W - goal).norm();
  int goal_node = -1;

  result.status = PlanStatus::Infeasible;
  std::uint64_t iteration = 0;
  for (;; ++iteration) {
    if (stop.shouldStop(iteration)) {
      result.status = PlanStatus::Timeout;
      result.message = "stop condition reached before the tree reached the goal";
      break;
    }
    if (tree.nodes_W.size() >= cfg_.max_nodes) {
      result.message = "node cap reached without reaching the goal";
      break;
    }
    // Sample(): goal bias (ours, keeps IRRT from stalling), else uniform in the bounds.
    const bool goal_sample = rng.uniform() < cfg_.goal_bias;
    Vec3 x_rand = goal;
    if (!goal_sample) {
      for (int i = 0; i < 3; ++i) x_rand[i] = rng.uniform(box.min[i], box.max[i]);
      // Alg. 2: keep X_rand only if U(X_rand) < U(X_new). Ours: after max_rejections
      // consecutive iterations that added no node (rejected, or blocked by a collision: the test
      // keeps funnelling samples into a trap otherwise), samples bypass the test until a node is
      // added, which keeps IRRT probabilistically complete.
      if (cfg_.potential_guided && failures < cfg_.max_rejections && potential(x_rand) >= u_new) {
        ++failures;
        ++result.stats.rejected_samples;
        continue;
      }
    }
    // Near() and Steer().
    const int near = grid.nearest(x_rand);
    if (near < 0) {  // only if every distance overflowed; samplingBounds() prevents it
      ++failures;
      continue;
    }
    const Vec3& x_near = tree.nodes_W[static_cast<size_t>(near)];
    const Vec3 delta = x_rand - x_near;
    const double dist = delta.norm();
    if (dist < 1e-9) {
      ++failures;
      continue;
    }
    const Vec3 x_new = dist <= cfg_.step ? x_rand : Vec3(x_near + delta * (cfg_.step / dist));
    // CollisionFree(): the whole segment with the safety radius.
    if (!world.isSegmentFree(x_near, x_new, radius)) {
      ++failures;
      continue;
    }
    failures = 0;
    const int id = static_cast<int>(tree.nodes_W.size());
    tree.nodes_W.push_back(x_new);
    tree.parent.push_back(near);
    grid.insert(id, x_new);
    if (cfg_.potential_guided) u_new = potential(x_new);
    const double d_goal = (x_new - goal).norm();
    if (d_goal < closest_d) {
      closest_d = d_goal;
      closest = id;
    }
    // Finish when the goal is within one step and the last segment is free.
    if (d_goal <= cfg_.step && world.isSegmentFree(x_new, goal, radius)) {
      if (d_goal > 0.0) {
        tree.nodes_W.push_back(goal);
        tree.parent.push_back(id);
        goal_node = id + 1;
      } else {
        goal_node = id;
      }
      result.status = PlanStatus::Exact;
      break;
    }
  }

  // Backtrack from the goal (or, for failures, from the node nearest to it).
  std::vector<Waypoint> reversed;
  for (int n = goal_node >= 0 ? goal_node : closest; n >= 0; n = tree.parent[static_cast<size_t>(n)])
    reversed.push_back({tree.nodes_W[static_cast<size_t>(n)], stage});
  result.path.assign(reversed.rbegin(), reversed.rend());
  result.path.front().stage = Stage::Start;
  if (result.status == PlanStatus::Exact) result.path.back().stage = Stage::Goal;
  result.stats.iterations = iteration;
  return result;
}

}  // namespace gapf::planning
