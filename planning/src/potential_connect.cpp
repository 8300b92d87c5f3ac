#include "potential_connect.hpp"

#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/planning/potential.hpp"
#include "gapf/planning/nearest_index.hpp"
#include "random.hpp"

#include <algorithm>
#include <limits>
#include <string>

namespace gapf::planning::detail {
namespace {

// Longest extension when ConnectConfig::range is 0: 20% of the longest side (OMPL takes 20% of the diagonal),
// capped so that one segment check stays cheap in voxel worlds and huge boxes.
constexpr double kMaxDefaultRange = 1000.0;
// Points of the global path are resampled at this before the candidate's greedy shortcut: the
// tree path's corners alone leave the cut longer than the route it stands for, which sends
// routes that are already short to a second candidate (issue 12, sixth pass: 2 m took
// paper-complex from 44 to 34 seeds of 100 with a second candidate, planning/README.md).
constexpr double kShortcutSpacing = 2.0;
// ... and at no more points than this (coarser on long paths): the greedy scan is quadratic in
// the worst case, and a kilometre route must not make it the global stage's cost.
constexpr double kMaxShortcutPoints = 512.0;
// New shortcut segments keep this much beyond the safety radius (as PathProcessingConfig).
constexpr double kShortcutMargin = 1e-3;

struct Tree {
  std::vector<Vec3> nodes;
  std::vector<int> parent;
  NearestIndex index;
  Vec3 target = Vec3::Zero();  // the other tree's root: what this tree's potential attracts to
  double u_last = 0.0;         // U(X_new) of Alg. 2: the potential of the last grown node
  int failures = 0;            // consecutive grow attempts that added no node
  int add(const Vec3& p, int par) {
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(p);
    parent.push_back(par);
    index.insert(id, p);
    return id;
  }
};

// Rejected: the segment was free but `accept` (Alg. 2's potential test) refused the node.
enum class Extend { Reached, Advanced, Trapped, Rejected };
constexpr auto kAcceptAll = [] { return true; };

}  // namespace

GlobalPath potentialConnect(const PlanningProblem& problem, const ConnectConfig& cfg, const StopCondition& stop,
                            std::uint64_t first_iteration) {
  const ProblemWorld world(problem);
  const double radius = problem.safety_radius;
  const Aabb box = samplingBounds(world.bounds());
  const double longest = (box.max - box.min).maxCoeff();
  const double range = cfg.range > 0.0 ? cfg.range : std::clamp(0.2 * longest, 1e-3, kMaxDefaultRange);
  Random rng(problem.seed);
  std::vector<NearObstacle> scratch;
  GlobalPath out;

  auto label = [](std::vector<Waypoint>& path) {
    for (Waypoint& w : path) w.stage = Stage::Irrt;
    path.front().stage = Stage::Start;
    path.back().stage = Stage::Goal;
  };

  // The straight line, when free, is the shortest path of all: nothing to search for.
  if (world.isSegmentFree(problem.start_W, problem.goal_W, radius)) {
    out.status = PlanStatus::Exact;
    out.path = {{problem.start_W, Stage::Start}, {problem.goal_W, Stage::Goal}};
    out.tree.nodes_W = {problem.start_W, problem.goal_W};
    out.tree.parent = {-1, 0};
    out.candidates = 1;
    return out;
  }

  // The last evaluation, kept: a sample within `range` of its tree becomes the new node itself,
  // whose U(X_new) Alg. 2 needs next, so the same Eq. 5 sum is not done twice.
  struct {
    Vec3 p = Vec3::Constant(std::numeric_limits<double>::quiet_NaN()), target = Vec3::Zero();
    double u = 0.0;
  } memo;
  auto potential = [&](const Vec3& p, const Vec3& target) {
    if (p == memo.p && target == memo.target) return memo.u;
    memo.p = p;
    memo.target = target;
    memo.u = totalPotential(world, p, target, radius, cfg.potential, scratch);
    return memo.u;
  };
  // One step of `tree` towards x: up to `range`, else (when `adaptive`) within the clearance
  // sphere of the near node. Segments are always checked exactly.
  // `from` >= 0: step from that node (the connect loop's last one, which is the nearest to its
  // fixed target after the first step) instead of querying the index. `accept` decides a free
  // step before its node is added (the grow step's potential test; see the loop).
  auto extend = [&](Tree& tree, const Vec3& x, bool adaptive, int& id, int from, auto&& accept) {
    const int near = from >= 0 ? from : tree.index.nearest(x);
    if (near < 0) return Extend::Trapped;
    const Vec3 x_near = tree.nodes[static_cast<size_t>(near)];
    const Vec3 delta = x - x_near;
    const double d = delta.norm();
    if (d < 1e-9) {
      if (!accept()) return Extend::Rejected;
      id = near;
      return Extend::Reached;
    }
    double step = std::min(d, range);
    // Reaching x: the node is x itself (x_near + delta need not round back to it).
    Vec3 x_new = step == d ? x : Vec3(x_near + delta * (step / d));
    if (!world.isSegmentFree(x_near, x_new, radius)) {
      if (!adaptive) return Extend::Trapped;
      // Blocked: retry within the clearance sphere of the near node (surface distance minus the
      // safety radius) when clearance_retry; with short_step > 0, with the longer of the two
      // first, then the shorter. Each retry is checked exactly.
      const double sphere = cfg.clearance_retry ? 0.99 * (world.clearance(x_near) - radius) : 0.0;
      const double first = std::min(step, std::max(sphere, cfg.short_step));
      const double second = cfg.short_step > 0.0 ? std::min(step, std::min(sphere, cfg.short_step)) : first;
      bool found = false;
      for (const double len : {first, second}) {
        if (!(len >= cfg.min_step) || len >= step) continue;
        x_new = x_near + delta * (len / d);
        if (world.isSegmentFree(x_near, x_new, radius)) {
          step = len;
          found = true;
          break;
        }
      }
      if (!found) return Extend::Trapped;
    }
    if (!accept()) return Extend::Rejected;
    id = tree.add(x_new, near);
    return step == d ? Extend::Reached : Extend::Advanced;
  };
  // Without either retry a blocked extension is trapped, as in RRT-Connect.
  const bool retry = cfg.clearance_retry || cfg.short_step > 0.0;
  auto branch = [](const Tree& t, int n) {
    std::vector<Vec3> b;
    for (; n >= 0; n = t.parent[static_cast<size_t>(n)]) b.push_back(t.nodes[static_cast<size_t>(n)]);
    return b;  // from n back to the root
  };

  std::uint64_t iteration = first_iteration;
  double best_length = std::numeric_limits<double>::infinity();
  bool stopped = false;
  std::vector<Vec3> partial{problem.start_W};
  // Candidates after the first share a budget of extra_iterations_factor x the iterations the
  // first took (counts, not time, so that a seed gives the same path on any machine).
  std::uint64_t extra_end = std::numeric_limits<std::uint64_t>::max();
  bool out_of_extra = false;
  for (int candidate = 0; candidate < cfg.candidates && !stopped && !out_of_extra; ++candidate) {
    Tree from_start, from_goal;
    from_start.target = problem.goal_W;
    from_goal.target = problem.start_W;
    from_start.add(problem.start_W, -1);
    from_goal.add(problem.goal_W, -1);
    from_start.u_last = potential(problem.start_W, problem.goal_W);
    from_goal.u_last = potential(problem.goal_W, problem.start_W);
    Tree* a = &from_start;
    Tree* b = &from_goal;
    bool connected = false;
    for (;; ++iteration, std::swap(a, b)) {
      if (stop.shouldStop(iteration)) {
        stopped = true;
        break;
      }
      if (iteration >= extra_end) {
        out_of_extra = true;
        break;
      }
      if (a->nodes.size() >= cfg.max_nodes || b->nodes.size() >= cfg.max_nodes) {
        if (stop.expired()) {  // the deadline came while the cap filled: it is what stopped us
          stopped = true;
          break;
        }
        const Tree* full = a->nodes.size() >= cfg.max_nodes ? a : b;
        out.message = std::string("node cap reached without connecting the trees (the ") +
                      (full == &from_start ? "start" : "goal") + " tree grew to " + std::to_string(full->nodes.size()) +
                      " nodes, the cap per tree)";
        break;
      }
      Vec3 x;
      for (int i = 0; i < 3; ++i) x[i] = rng.uniform(box.min[i], box.max[i]);
      // After a first route: a sample outside the prolate spheroid with foci start and goal and
      // transverse diameter best_length cannot lie on a shorter route (informed sampling's bound,
      // Gammell et al.), so it is rejected before any obstacle query or tree search. Both roots
      // are foci and the spheroid is convex, so the candidate's trees stay inside it.
      if (candidate > 0 && (x - problem.start_W).norm() + (x - problem.goal_W).norm() >= best_length) {
        ++out.rejected;
        continue;
      }
      // Alg. 2's test towards this tree's target, lazily: U >= U_att, so a sample whose attractive
      // term alone is not below U(X_new) is rejected without an obstacle query. Eq. 5 in full is
      // evaluated only once the extension's segment is known to be free: the sample is kept iff
      // both pass, so the order changes no decision, and in clutter most extensions are blocked
      // (issue 12, sixth pass: at 10,000 obstacles a segment check costs a third of an Eq. 5 sum).
      const bool test = a->failures < cfg.max_rejections;
      if (test && attractivePotential((x - a->target).norm(), cfg.potential) >= a->u_last) {
        ++a->failures;
        ++out.rejected;
        continue;
      }
      auto passes = [&] { return !test || potential(x, a->target) < a->u_last; };
      int grown = -1;
      const Extend grow = extend(*a, x, retry, grown, -1, passes);
      if (grow == Extend::Trapped || grow == Extend::Rejected) {
        ++a->failures;
        if (grow == Extend::Rejected) ++out.rejected;
        continue;
      }
      a->failures = 0;
      a->u_last = potential(a->nodes[static_cast<size_t>(grown)], a->target);
      // Connect: the other tree steps greedily towards the new node until it reaches or is blocked.
      const Vec3 x_new = a->nodes[static_cast<size_t>(grown)];
      int reached = -1;
      Extend e = Extend::Advanced;
      // The greedy walk is bounded too: by the node cap (memory stays bounded with no deadline)
      // and by the deadline, which then ends the search as the deadline.
      bool deadline = false;
      for (std::uint64_t k = 1; e == Extend::Advanced && b->nodes.size() < cfg.max_nodes; ++k) {
        e = extend(*b, x_new, false, reached, k == 1 ? -1 : reached, kAcceptAll);
        if (k % 64 == 0 && stop.expired()) {
          deadline = true;
          break;
        }
      }
      if (deadline && e != Extend::Reached) {
        stopped = true;
        break;
      }
      if (e != Extend::Reached) continue;
      connected = true;
      // start .. x_new .. goal
      std::vector<Vec3> half_a = branch(*a, grown), half_b = branch(*b, reached);
      std::vector<Vec3> joined(half_a.rbegin(), half_a.rend());
      joined.insert(joined.end(), half_b.begin() + 1, half_b.end());  // x_new is in both
      if (a == &from_goal) std::reverse(joined.begin(), joined.end());
      std::vector<Waypoint> path;
      for (const Vec3& p : joined) path.push_back({p, Stage::Irrt});
      label(path);
      // Compare candidates after a greedy shortcut (the cheap part of the post-processing).
      const double spacing = std::max(kShortcutSpacing, pathLength(path) / kMaxShortcutPoints);
      std::vector<Waypoint> cut = shortcutGreedy(world, resamplePath(path, spacing), radius + kShortcutMargin, &stop);
      for (Waypoint& w : cut) w.shortcut = false;
      label(cut);
      const double length = pathLength(cut);
      ++out.candidates;
      if (out.candidates == 1) {
        const std::uint64_t first = iteration + 1 - first_iteration;
        if (cfg.extra_candidates_max_iterations > 0 && first > cfg.extra_candidates_max_iterations)
          out_of_extra = true;  // a hard world: keep the first candidate (checked after this one is kept)
        const double extra = cfg.extra_iterations_factor * static_cast<double>(iteration + 1 - first_iteration);
        extra_end = extra >= 1e18 ? extra_end : iteration + 1 + static_cast<std::uint64_t>(extra);
      }
      // Satisficing: a path this close to the straight line leaves too little to gain.
      if (length <= cfg.good_enough_ratio * (problem.goal_W - problem.start_W).norm()) out_of_extra = true;
      if (length < best_length) {
        best_length = length;
        out.path = std::move(cut);
        out.tree.nodes_W = from_start.nodes;
        out.tree.parent = from_start.parent;
        const int offset = static_cast<int>(from_start.nodes.size());
        for (size_t i = 0; i < from_goal.nodes.size(); ++i) {
          out.tree.nodes_W.push_back(from_goal.nodes[i]);
          out.tree.parent.push_back(from_goal.parent[i] < 0 ? -1 : from_goal.parent[i] + offset);
        }
      }
      break;
    }
    if (!connected && out.candidates == 0) {
      // The best partial path: the start tree's node closest to the goal.
      int closest = 0;
      double closest_d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < from_start.nodes.size(); ++i) {
        const double d = (from_start.nodes[i] - problem.goal_W).norm();
        if (d < closest_d) {
          closest_d = d;
          closest = static_cast<int>(i);
        }
      }
      partial = branch(from_start, closest);
      std::reverse(partial.begin(), partial.end());
      out.tree.nodes_W = from_start.nodes;
      out.tree.parent = from_start.parent;
    }
    if (!connected) break;  // the stop condition, the node cap or the extra budget ended it
  }
  out.iterations = iteration - first_iteration;
  if (out.candidates > 0) {
    out.status = PlanStatus::Exact;
    out.message.clear();
    return out;
  }
  out.status = stopped ? PlanStatus::Timeout : PlanStatus::Infeasible;
  if (stopped) out.message = "stop condition reached before the trees connected";
  for (const Vec3& p : partial) out.path.push_back({p, Stage::Irrt});
  out.path.front().stage = Stage::Start;
  return out;
}

}  // namespace gapf::planning::detail
