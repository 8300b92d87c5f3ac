// MOD-RRT* (ref [44], Qi et al.), path-generation procedure; tools/bench/README.md "Baselines".
#include "gapf/planning/baselines.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/planning/nearest_index.hpp"
#include "random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace gapf::planning {
namespace {

struct Candidate {
  std::vector<Waypoint> path;
  double length = 0.0;
  double smoothness = 0.0;
};

}  // namespace

ModRrtStarPlanner::ModRrtStarPlanner(const ModRrtStarConfig& cfg) : cfg_(cfg) {
  validateParams(cfg_, "mod_rrt_star");  // the ranges declared in params.cpp
}

PlanResult ModRrtStarPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  return detail::solveTimed(problem, "mod_rrt_star", [&](const World& world) { return grow(problem, world, stop); });
}

PlanResult ModRrtStarPlanner::grow(const PlanningProblem& problem, const World& world, const StopCondition& stop) const {
  const Aabb box = detail::samplingBounds(world.bounds());
  const Vec3& goal = problem.goal_W;
  const double radius = problem.safety_radius;

  detail::Random rng(problem.seed);
  // One k-d tree for both queries (nearest node and the fixed-radius neighbourhood).
  detail::NearestIndex grid;
  PlanResult result;
  std::vector<Vec3>& nodes = result.tree.nodes_W;
  std::vector<int>& parent = result.tree.parent;
  std::vector<double> cost;                 // path length from the start through the tree
  std::vector<std::vector<int>> children;   // for cost propagation after a rewire
  std::vector<int> goal_nodes;              // nodes with a free segment to the goal within goal_radius
  auto add = [&](const Vec3& p, int par, double c) {
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(p);
    parent.push_back(par);
    cost.push_back(c);
    children.emplace_back();
    if (par >= 0) children[static_cast<size_t>(par)].push_back(id);
    grid.insert(id, p);
    return id;
  };
  add(problem.start_W, -1, 0.0);

  int closest = 0;
  double closest_d = (problem.start_W - goal).norm();
  std::uint64_t end_iteration = std::numeric_limits<std::uint64_t>::max();
  std::vector<int> near;
  std::vector<int> order;
  std::vector<int> stack;
  result.status = PlanStatus::Infeasible;
  std::uint64_t iteration = 0;
  for (;; ++iteration) {
    if (iteration >= end_iteration) break;  // grown past the first solution as configured
    if (stop.shouldStop(iteration)) {
      if (goal_nodes.empty()) {
        result.status = PlanStatus::Timeout;
        result.message = "stop condition reached before the tree reached the goal";
      }
      break;
    }
    if (nodes.size() >= cfg_.max_nodes) {
      if (goal_nodes.empty()) result.message = "node cap reached without reaching the goal";
      break;
    }
    Vec3 x_rand = goal;
    if (!(rng.uniform() < cfg_.goal_bias))
      for (int i = 0; i < 3; ++i) x_rand[i] = rng.uniform(box.min[i], box.max[i]);
    const int n_near = grid.nearest(x_rand);
    if (n_near < 0) {  // only if every distance overflowed; samplingBounds() prevents it
      continue;
    }
    const Vec3 x_near = nodes[static_cast<size_t>(n_near)];
    const Vec3 delta = x_rand - x_near;
    const double dist = delta.norm();
    if (dist < 1e-9) continue;
    const Vec3 x_new = dist <= cfg_.step ? x_rand : Vec3(x_near + delta * (cfg_.step / dist));
    if (!world.isSegmentFree(x_near, x_new, radius)) continue;

    // RRT* ChooseParent: the neighbour giving the shortest path, tried in order of that length.
    grid.within(x_new, cfg_.rewire_radius, near);
    order = near;
    auto via = [&](int n) { return cost[static_cast<size_t>(n)] + (nodes[static_cast<size_t>(n)] - x_new).norm(); };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return via(a) < via(b); });
    int best_parent = n_near;
    double best_cost = via(n_near);
    for (int n : order) {
      if (via(n) >= best_cost) break;
      if (world.isSegmentFree(nodes[static_cast<size_t>(n)], x_new, radius)) {
        best_parent = n;
        best_cost = via(n);
        break;
      }
    }
    const int id = add(x_new, best_parent, best_cost);

    // RRT* Rewire: neighbours reached more cheaply through the new node change parent; the
    // saving propagates to their subtrees.
    for (int n : near) {
      if (n == best_parent) continue;
      const double c = best_cost + (nodes[static_cast<size_t>(n)] - x_new).norm();
      if (c >= cost[static_cast<size_t>(n)] - 1e-12) continue;
      if (!world.isSegmentFree(x_new, nodes[static_cast<size_t>(n)], radius)) continue;
      auto& siblings = children[static_cast<size_t>(parent[static_cast<size_t>(n)])];
      siblings.erase(std::find(siblings.begin(), siblings.end(), n));
      parent[static_cast<size_t>(n)] = id;
      children[static_cast<size_t>(id)].push_back(n);
      const double saving = cost[static_cast<size_t>(n)] - c;
      stack.assign(1, n);
      while (!stack.empty()) {
        const int m = stack.back();
        stack.pop_back();
        cost[static_cast<size_t>(m)] -= saving;
        for (int k : children[static_cast<size_t>(m)]) stack.push_back(k);
      }
    }

    const double d_goal = (x_new - goal).norm();
    if (d_goal < closest_d) {
      closest_d = d_goal;
      closest = id;
    }
    if (d_goal <= cfg_.goal_radius && world.isSegmentFree(x_new, goal, radius)) {
      if (goal_nodes.empty()) {
        // Ours: keep growing for a share of the effort the first solution took, to gather
        // candidates (Qi et al. grow a fixed sample budget).
        const auto extra = std::max<std::uint64_t>(cfg_.min_extra_iterations,
                                                   static_cast<std::uint64_t>(cfg_.extra_iterations_factor * double(iteration)));
        end_iteration = iteration + extra;
      }
      goal_nodes.push_back(id);
    }
  }

  auto backtrack = [&](int n) {
    std::vector<Waypoint> reversed;
    for (; n >= 0; n = parent[static_cast<size_t>(n)]) reversed.push_back({nodes[static_cast<size_t>(n)], Stage::Rrt});
    std::vector<Waypoint> path(reversed.rbegin(), reversed.rend());
    path.front().stage = Stage::Start;
    return path;
  };

  if (goal_nodes.empty()) {
    if (result.status == PlanStatus::Infeasible && result.message.empty()) result.message = "no goal connection found";
    result.path = backtrack(closest);
  } else {
    // Multi-objective choice (Qi et al.): the Pareto front over (length, smoothness) of the
    // candidate paths, then the front member with the least weighted sum of min-max normalised
    // objectives (ties: the earliest candidate).
    std::vector<Candidate> cands;
    for (int n : goal_nodes) {
      Candidate c;
      c.path = backtrack(n);
      if (nodes[static_cast<size_t>(n)] != goal) c.path.push_back({goal, Stage::Goal});
      c.path.back().stage = Stage::Goal;
      c.length = pathLength(c.path);
      c.smoothness = turningAngleSum(c.path);
      cands.push_back(std::move(c));
    }
    std::vector<size_t> front;
    for (size_t i = 0; i < cands.size(); ++i) {
      bool dominated = false;
      for (size_t j = 0; j < cands.size() && !dominated; ++j)
        dominated = j != i && cands[j].length <= cands[i].length && cands[j].smoothness <= cands[i].smoothness &&
                    (cands[j].length < cands[i].length || cands[j].smoothness < cands[i].smoothness);
      if (!dominated) front.push_back(i);
    }
    double lmin = std::numeric_limits<double>::infinity(), lmax = -lmin, smin = lmin, smax = -lmin;
    for (size_t i : front) {
      lmin = std::min(lmin, cands[i].length), lmax = std::max(lmax, cands[i].length);
      smin = std::min(smin, cands[i].smoothness), smax = std::max(smax, cands[i].smoothness);
    }
    auto norm = [](double v, double lo, double hi) { return hi > lo ? (v - lo) / (hi - lo) : 0.0; };
    size_t chosen = front.front();
    double chosen_score = std::numeric_limits<double>::infinity();
    for (size_t i : front) {
      const double score = cfg_.length_weight * norm(cands[i].length, lmin, lmax) +
                           (1.0 - cfg_.length_weight) * norm(cands[i].smoothness, smin, smax);
      if (score < chosen_score) {
        chosen = i;
        chosen_score = score;
      }
    }
    result.path = std::move(cands[chosen].path);
    // Qi et al.'s shortcutting of the initial path: tree vertices only (no resampling), checked
    // with a small margin like every post-processing segment.
    if (cfg_.shortcut) result.path = shortcutGreedy(world, result.path, radius + 1e-3);
    result.status = PlanStatus::Exact;
    result.message = std::to_string(cands.size()) + " candidate paths, " + std::to_string(front.size()) + " on the Pareto front";
  }
  result.stats.iterations = iteration;
  return result;
}

}  // namespace gapf::planning
