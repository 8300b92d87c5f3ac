#include "potential_connect.hpp"

#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/planning/potential.hpp"
#include "gapf/planning/nearest_index.hpp"
#include "random.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <string>
#include <tuple>
#include <utility>

namespace gapf::planning::detail {
namespace {

// Longest extension when ConnectConfig::range is 0: 20% of the longest side (OMPL takes 20% of the diagonal),
// capped so that one segment check stays cheap in voxel worlds and huge boxes.
constexpr double kMaxDefaultRange = 1000.0;
// Points of the global path are resampled at this before the candidate's greedy shortcut: the
// tree path's corners alone leave the cut longer than the route it stands for, which sends
// routes that are already short to a second candidate (2 m took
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

void label(std::vector<Waypoint>& path) {
  for (Waypoint& w : path) w.stage = Stage::Irrt;
  path.front().stage = Stage::Start;
  path.back().stage = Stage::Goal;
}

// From node n back to the root.
std::vector<Vec3> branch(const Tree& t, int n) {
  std::vector<Vec3> b;
  for (; n >= 0; n = t.parent[static_cast<size_t>(n)]) b.push_back(t.nodes[static_cast<size_t>(n)]);
  return b;
}

struct RoadmapGraph;

// One potentialConnect call: the candidates' searches, one after the other, and the best route.
class ConnectSearch {
 public:
  ConnectSearch(const PlanningProblem& problem, const ConnectConfig& cfg, const StopCondition& stop, std::uint64_t first_iteration)
      : problem_(problem),
        problem_world_(problem),
        world_(problem_world_.get()),
        cfg_(cfg),
        stop_(stop),
        radius_(problem.safety_radius),
        box_(samplingBounds(world_.bounds())),
        range_(cfg.range > 0.0 ? cfg.range : std::clamp(0.2 * (box_.max - box_.min).maxCoeff(), 1e-3, kMaxDefaultRange)),
        // Without either retry a blocked extension is trapped, as in RRT-Connect.
        retry_(cfg.clearance_retry || cfg.short_step > 0.0),
        rng_(problem.seed),
        first_iteration_(first_iteration),
        iteration_(first_iteration) {}

  GlobalPath run();

 private:
  enum class Outcome { Connected, Stopped, OutOfExtra, NodeCap };

  bool straightLineFree();
  double potential(const Vec3& p, const Vec3& target);
  template <class Accept>
  Extend extend(Tree& tree, const Vec3& x, bool adaptive, int& id, int from, Accept&& accept);
  bool retryWithin(const Vec3& x_near, const Vec3& delta, double d, double& step, Vec3& x_new);
  Outcome searchCandidate(int candidate, Tree& from_start, Tree& from_goal);
  Vec3 sample();
  bool connectOther(Tree& b, const Vec3& x_new, int& reached, bool& deadline);
  void keepRoute(const Tree& a, int grown, const Tree& b, int reached, const Tree& from_start, const Tree& from_goal);
  bool keepPath(std::vector<Vec3> joined, const Tree& from_start, const Tree& from_goal, bool new_candidate = true);
  void keepPartial(const Tree& from_start);
  bool sampleRoadmap(std::uint64_t budget);
  bool roadmapPhase(const Tree& from_start, const Tree& from_goal);
  std::vector<Vec3> routeOverTrees(const Tree& from_start, const Tree& from_goal);
  template <class NearNodes>
  std::vector<int> lazyAStar(const RoadmapGraph& graph, NearNodes&& nearNodes);

  const PlanningProblem& problem_;
  const ProblemWorld problem_world_;
  const World& world_;
  const ConnectConfig& cfg_;
  const StopCondition& stop_;
  const double radius_;
  const Aabb box_;
  const double range_;
  const bool retry_;
  Random rng_;
  std::vector<NearObstacle> scratch_;
  GlobalPath out_;
  const std::uint64_t first_iteration_;
  std::uint64_t iteration_;
  double best_length_ = std::numeric_limits<double>::infinity();
  std::vector<Vec3> partial_{problem_.start_W};
  // Candidates after the first share a budget of extra_iterations_factor x the iterations the
  // first took (counts, not time, so that a seed gives the same path on any machine).
  std::uint64_t extra_end_ = std::numeric_limits<std::uint64_t>::max();
  bool out_of_extra_ = false;
  std::uint64_t first_samples_ = 0;  // samples the first candidate took
  bool good_enough_ = false;         // the satisficing rule ended the search
  // Where the first candidate's trees met: (start-tree node, goal-tree node).
  std::pair<int, int> link_{-1, -1};
  std::vector<Vec3> roadmap_;  // the roadmap phase's free samples
  // The last evaluation, kept: a sample within `range` of its tree becomes the new node itself,
  // whose U(X_new) Alg. 2 needs next, so the same Eq. 5 sum is not done twice.
  struct {
    Vec3 p = Vec3::Constant(std::numeric_limits<double>::quiet_NaN()), target = Vec3::Zero();
    double u = 0.0;
  } memo_;
};

// The straight line, when free, is the shortest path of all: nothing to search for.
bool ConnectSearch::straightLineFree() {
  if (!world_.isSegmentFree(problem_.start_W, problem_.goal_W, radius_)) return false;
  out_.status = PlanStatus::Exact;
  out_.path = {{problem_.start_W, Stage::Start}, {problem_.goal_W, Stage::Goal}};
  out_.tree.nodes_W = {problem_.start_W, problem_.goal_W};
  out_.tree.parent = {-1, 0};
  out_.candidates = 1;
  return true;
}

double ConnectSearch::potential(const Vec3& p, const Vec3& target) {
  if (p == memo_.p && target == memo_.target) return memo_.u;
  memo_.p = p;
  memo_.target = target;
  memo_.u = totalPotential(world_, p, target, radius_, cfg_.potential, scratch_);
  return memo_.u;
}

// A blocked extension retried within the clearance sphere of the near node (surface distance minus
// the safety radius) when clearance_retry; with short_step > 0, with the longer of the two first,
// then the shorter. Each retry is checked exactly.
bool ConnectSearch::retryWithin(const Vec3& x_near, const Vec3& delta, double d, double& step, Vec3& x_new) {
  const double sphere = cfg_.clearance_retry ? 0.99 * (world_.clearance(x_near) - radius_) : 0.0;
  const double first = std::min(step, std::max(sphere, cfg_.short_step));
  const double second = cfg_.short_step > 0.0 ? std::min(step, std::min(sphere, cfg_.short_step)) : first;
  for (const double len : {first, second}) {
    if (!(len >= cfg_.min_step) || len >= step) continue;
    x_new = x_near + delta * (len / d);
    if (world_.isSegmentFree(x_near, x_new, radius_)) {
      step = len;
      return true;
    }
  }
  return false;
}

// One step of `tree` towards x: up to `range`, else (when `adaptive`) within the clearance sphere
// of the near node. Segments are always checked exactly. `from` >= 0: step from that node (the
// connect loop's last one, which is the nearest to its fixed target after the first step) instead
// of querying the index. `accept` decides a free step before its node is added (the grow step's
// potential test; see searchCandidate).
template <class Accept>
Extend ConnectSearch::extend(Tree& tree, const Vec3& x, bool adaptive, int& id, int from, Accept&& accept) {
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
  double step = std::min(d, range_);
  // Reaching x: the node is x itself (x_near + delta need not round back to it).
  Vec3 x_new = step == d ? x : Vec3(x_near + delta * (step / d));
  if (!world_.isSegmentFree(x_near, x_new, radius_) && !(adaptive && retryWithin(x_near, delta, d, step, x_new)))
    return Extend::Trapped;
  if (!accept()) return Extend::Rejected;
  id = tree.add(x_new, near);
  return step == d ? Extend::Reached : Extend::Advanced;
}

Vec3 ConnectSearch::sample() {
  Vec3 x;
  for (int i = 0; i < 3; ++i) x[i] = rng_.uniform(box_.min[i], box_.max[i]);
  return x;
}

// Connect: the other tree steps greedily towards the new node until it reaches or is blocked. The
// greedy walk is bounded too: by the node cap (memory stays bounded with no deadline) and by the
// deadline (`deadline` set), which then ends the search as the deadline.
bool ConnectSearch::connectOther(Tree& b, const Vec3& x_new, int& reached, bool& deadline) {
  Extend e = Extend::Advanced;
  deadline = false;
  for (std::uint64_t k = 1; e == Extend::Advanced && b.nodes.size() < cfg_.max_nodes; ++k) {
    e = extend(b, x_new, false, reached, k == 1 ? -1 : reached, kAcceptAll);
    if (k % 64 == 0 && stop_.expired()) {
      deadline = true;
      break;
    }
  }
  return e == Extend::Reached;
}

// The connected route start .. x_new .. goal, compared with the best so far after a greedy
// shortcut (the cheap part of the post-processing); sets the extra candidates' budget after the
// first.
void ConnectSearch::keepRoute(const Tree& a, int grown, const Tree& b, int reached, const Tree& from_start, const Tree& from_goal) {
  std::vector<Vec3> half_a = branch(a, grown), half_b = branch(b, reached);
  std::vector<Vec3> joined(half_a.rbegin(), half_a.rend());
  joined.insert(joined.end(), half_b.begin() + 1, half_b.end());  // x_new is in both
  if (&a == &from_goal) std::reverse(joined.begin(), joined.end());
  if (out_.candidates == 0) link_ = &a == &from_start ? std::pair{grown, reached} : std::pair{reached, grown};
  keepPath(std::move(joined), from_start, from_goal);
}

// A route start..goal compared with the best so far after a greedy shortcut (the cheap part of
// the post-processing); true if it is the new best. Sets the extra candidates' budget after the
// first.
bool ConnectSearch::keepPath(std::vector<Vec3> joined, const Tree& from_start, const Tree& from_goal, bool new_candidate) {
  std::vector<Waypoint> path;
  for (const Vec3& p : joined) path.push_back({p, Stage::Irrt});
  label(path);
  const double spacing = std::max(kShortcutSpacing, pathLength(path) / kMaxShortcutPoints);
  std::vector<Waypoint> cut = shortcutGreedy(world_, resamplePath(path, spacing), radius_ + kShortcutMargin, &stop_);
  for (Waypoint& w : cut) w.shortcut = false;
  label(cut);
  const double length = pathLength(cut);
  if (new_candidate) ++out_.candidates;
  if (new_candidate && out_.candidates == 1) {
    const std::uint64_t first = iteration_ + 1 - first_iteration_;
    first_samples_ = first;
    if (cfg_.extra_candidates_max_iterations > 0 && first > cfg_.extra_candidates_max_iterations)
      out_of_extra_ = true;  // a hard world: keep the first candidate (checked after this one is kept)
    const double extra = cfg_.extra_iterations_factor * static_cast<double>(iteration_ + 1 - first_iteration_);
    extra_end_ = extra >= 1e18 ? extra_end_ : iteration_ + 1 + static_cast<std::uint64_t>(extra);
  }
  // Satisficing: a path this close to the straight line leaves too little to gain.
  if (length <= cfg_.good_enough_ratio * (problem_.goal_W - problem_.start_W).norm()) out_of_extra_ = good_enough_ = true;
  if (!(length < best_length_)) return false;
  best_length_ = length;
  out_.path = std::move(cut);
  out_.tree.nodes_W = from_start.nodes;
  out_.tree.parent = from_start.parent;
  const int offset = static_cast<int>(from_start.nodes.size());
  for (size_t i = 0; i < from_goal.nodes.size(); ++i) {
    out_.tree.nodes_W.push_back(from_goal.nodes[i]);
    out_.tree.parent.push_back(from_goal.parent[i] < 0 ? -1 : from_goal.parent[i] + offset);
  }
  return true;
}

// The roadmap phase's samples: uniform in the sampling box, kept if inside the informed bound of
// the best route so far and free (one point query each: their edges are checked only when the
// route search needs them, as in lazy PRM), up to max_nodes of them (memory stays bounded). False
// if the stop condition ended it.
bool ConnectSearch::sampleRoadmap(std::uint64_t budget) {
  const std::uint64_t end = iteration_ + budget;
  for (++iteration_; iteration_ < end && roadmap_.size() < cfg_.max_nodes; ++iteration_) {
    if (stop_.shouldStop(iteration_)) return false;
    const Vec3 x = sample();
    if ((x - problem_.start_W).norm() + (x - problem_.goal_W).norm() >= best_length_) {
      ++out_.rejected;
      continue;
    }
    if (world_.isFree(x, radius_)) roadmap_.push_back(x);
  }
  return true;
}

// The roadmap phase after a first route: `roadmap_rounds` rounds of sampling (the budget shared
// equally), each followed by the shortest route over the roadmap, which becomes the best route
// if its greedy shortcut is shorter; so each round samples inside the informed bound of the last
// one's route. False if the stop condition ended it (the best route so far stands).
bool ConnectSearch::roadmapPhase(const Tree& from_start, const Tree& from_goal) {
  const double budget = std::max(cfg_.roadmap_iterations_factor * static_cast<double>(first_samples_),
                                 static_cast<double>(cfg_.roadmap_min_samples));
  const int rounds = std::max(1, cfg_.roadmap_rounds);
  const double per_round = std::min(budget / rounds, 1e18);
  for (int r = 0; r < rounds; ++r) {
    if (!sampleRoadmap(static_cast<std::uint64_t>(per_round))) return false;
    std::vector<Vec3> route = routeOverTrees(from_start, from_goal);
    if (route.empty() && stop_.expired()) return false;
    if (!route.empty()) keepPath(std::move(route), from_start, from_goal, false);
  }
  return true;
}

// The graph the roadmap phase searches: both trees' nodes (start tree first, then goal tree),
// then the roadmap samples; the free edges (the tree edges and the link where the trees met, both
// ways) as a CSR adjacency. Tree nodes outside the informed bound of the best route cannot lie on
// a shorter one and are left out (the roots are its foci, always in; halls: the same routes,
// about 5% less time).
struct RoadmapGraph {
  RoadmapGraph(const Tree& from_start, const Tree& from_goal, const std::vector<Vec3>& roadmap, std::pair<int, int> link,
               const PlanningProblem& problem, double best_length)
      : start_tree(from_start), goal_tree(from_goal), samples(roadmap), ns(static_cast<int>(from_start.nodes.size())),
        nt(ns + static_cast<int>(from_goal.nodes.size())), n(nt + static_cast<int>(roadmap.size())), inside(static_cast<size_t>(n), 1) {
    for (int i = 0; i < nt; ++i)
      inside[static_cast<size_t>(i)] = (pos(i) - problem.start_W).norm() + (pos(i) - problem.goal_W).norm() < best_length ? 1 : 0;
    inside[0] = inside[static_cast<size_t>(ns)] = 1;
    auto each_free = [&](auto&& f) {
      auto edge = [&](int u, int v) {
        if (inside[static_cast<size_t>(u)] && inside[static_cast<size_t>(v)]) f(u, v);
      };
      for (int i = 1; i < ns; ++i) edge(i, start_tree.parent[static_cast<size_t>(i)]);
      for (int i = 1; i < nt - ns; ++i) edge(i + ns, goal_tree.parent[static_cast<size_t>(i)] + ns);
      edge(link.first, link.second + ns);
    };
    degree.assign(static_cast<size_t>(n) + 1, 0);
    each_free([&](int u, int v) {
      ++degree[static_cast<size_t>(u) + 1];
      ++degree[static_cast<size_t>(v) + 1];
    });
    for (size_t i = 1; i < degree.size(); ++i) degree[i] += degree[i - 1];
    adj.resize(static_cast<size_t>(degree.back()));
    std::vector<int> fill(degree.begin(), degree.end() - 1);
    each_free([&](int u, int v) {
      adj[static_cast<size_t>(fill[static_cast<size_t>(u)]++)] = v;
      adj[static_cast<size_t>(fill[static_cast<size_t>(v)]++)] = u;
    });
  }
  const Vec3& pos(int i) const {
    return i < ns ? start_tree.nodes[static_cast<size_t>(i)] : i < nt ? goal_tree.nodes[static_cast<size_t>(i - ns)] : samples[static_cast<size_t>(i - nt)];
  }
  int start() const { return 0; }
  int goal() const { return ns; }  // the goal tree's root

  const Tree& start_tree;
  const Tree& goal_tree;
  const std::vector<Vec3>& samples;
  const int ns, nt, n;
  std::vector<std::uint8_t> inside;
  std::vector<int> degree, adj;
};

// The shortest route over the roadmap (both trees' nodes and the roadmap samples) by lazy A*
// (Euclidean heuristic, admissible): the tree edges and the link where the trees met are free; an
// edge from a node to one of its roadmap_neighbours nearest roadmap nodes within roadmap_radius
// is checked only when A* first settles a node through it. It can go through doors and shafts that
// neither tree's route used; the caller keeps it only if shorter after the greedy shortcut, so the
// first route is never lengthened. Empty if no route is left (tree nodes outside the informed
// bound are left out) or the deadline came.
std::vector<Vec3> ConnectSearch::routeOverTrees(const Tree& from_start, const Tree& from_goal) {
  const RoadmapGraph graph(from_start, from_goal, roadmap_, link_, problem_, best_length_);
  const std::size_t k = static_cast<std::size_t>(cfg_.roadmap_neighbours);
  const bool near_edges = k > 0 && cfg_.roadmap_radius > 0.0;
  std::vector<Vec3> all;
  std::vector<int> ids;  // index in `all` -> node
  if (near_edges) {
    all.reserve(static_cast<size_t>(graph.n));
    for (int i = 0; i < graph.n; ++i)
      if (graph.inside[static_cast<size_t>(i)]) {
        all.push_back(graph.pos(i));
        ids.push_back(i);
      }
  }
  const StaticNearestIndex index(std::move(all));
  std::vector<std::pair<int, double>> near;
  // Neighbours of v that are not known to be free: its nearest roadmap nodes.
  auto nearNodes = [&](const Vec3& pv, auto&& f) {
    if (!near_edges) return;
    index.nearestK(pv, k + 1, cfg_.roadmap_radius, near);  // v itself is one of them
    for (const auto& [j, d2] : near) f(ids[static_cast<size_t>(j)]);
  };
  const std::vector<int> parent = lazyAStar(graph, nearNodes);
  if (parent.empty()) return {};
  std::vector<Vec3> route;
  for (int v = graph.goal(); v >= 0; v = parent[static_cast<size_t>(v)]) route.push_back(graph.pos(v));
  std::reverse(route.begin(), route.end());
  return route;
}

// Lazy A* from graph.start() to graph.goal(): the graph's edges are free; the edges to
// nearNodes(p_v, f) are checked when first taken. The parents of the settled nodes, or empty when
// the goal is not reached or the deadline came.
template <class NearNodes>
std::vector<int> ConnectSearch::lazyAStar(const RoadmapGraph& graph, NearNodes&& nearNodes) {
  const int n = graph.n, goal = graph.goal();
  const Vec3& goal_p = graph.pos(goal);
  std::vector<double> cost(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  std::vector<std::uint8_t> closed(static_cast<size_t>(n), 0);
  // (f, node, from, checked, g): ties broken by node and from, so the route is deterministic.
  using Entry = std::tuple<double, int, int, int, double>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  open.push({(graph.pos(graph.start()) - goal_p).norm(), graph.start(), -1, 1, 0.0});
  cost[static_cast<size_t>(graph.start())] = 0.0;
  std::uint64_t settled = 0;
  while (!open.empty()) {
    // Named copies, not structured bindings: relax below captures them (C++17 lambdas cannot
    // capture bindings; clang 14 refuses it).
    const Entry top = open.top();
    open.pop();
    const int v = std::get<1>(top), from = std::get<2>(top);
    const bool checked = std::get<3>(top) != 0;
    const double g = std::get<4>(top);
    if (closed[static_cast<size_t>(v)]) continue;
    if (!checked) {
      // Checked at most once per (from, v): from is closed, so this entry is its only one to v.
      if (!world_.isSegmentFree(graph.pos(from), graph.pos(v), radius_)) continue;
      if (g < cost[static_cast<size_t>(v)]) cost[static_cast<size_t>(v)] = g;
    }
    closed[static_cast<size_t>(v)] = 1;
    ++settled;
    parent[static_cast<size_t>(v)] = from;
    if (v == goal) return parent;
    if ((settled & 255) == 0 && stop_.expired()) return {};
    const Vec3& pv = graph.pos(v);
    // cost[] holds the best cost through an edge known to be free: an unchecked entry cheaper
    // than that may turn out blocked, so it never hides a dearer free one.
    auto relax = [&](int w, bool known_free) {
      if (closed[static_cast<size_t>(w)]) return;
      const double gw = g + (graph.pos(w) - pv).norm();
      if (!(gw < cost[static_cast<size_t>(w)])) return;
      if (known_free) cost[static_cast<size_t>(w)] = gw;
      open.push({gw + (graph.pos(w) - goal_p).norm(), w, v, known_free ? 1 : 0, gw});
    };
    for (int e = graph.degree[static_cast<size_t>(v)]; e < graph.degree[static_cast<size_t>(v) + 1]; ++e)
      relax(graph.adj[static_cast<size_t>(e)], true);
    nearNodes(pv, [&](int w) { relax(w, false); });
  }
  return {};
}

// The best partial path when nothing connected: the start tree's node closest to the goal.
void ConnectSearch::keepPartial(const Tree& from_start) {
  int closest = 0;
  double closest_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < from_start.nodes.size(); ++i) {
    const double d = (from_start.nodes[i] - problem_.goal_W).norm();
    if (d < closest_d) {
      closest_d = d;
      closest = static_cast<int>(i);
    }
  }
  partial_ = branch(from_start, closest);
  std::reverse(partial_.begin(), partial_.end());
  out_.tree.nodes_W = from_start.nodes;
  out_.tree.parent = from_start.parent;
}

// One candidate: the two trees grow (Alg. 2's potential test on the growing one) and connect
// (RRT-Connect), swapping roles every sample, until they meet or a budget ends the search.
ConnectSearch::Outcome ConnectSearch::searchCandidate(int candidate, Tree& from_start, Tree& from_goal) {
  Tree* a = &from_start;
  Tree* b = &from_goal;
  for (;; ++iteration_, std::swap(a, b)) {
    if (stop_.shouldStop(iteration_)) return Outcome::Stopped;
    if (iteration_ >= extra_end_) return Outcome::OutOfExtra;
    if (a->nodes.size() >= cfg_.max_nodes || b->nodes.size() >= cfg_.max_nodes) {
      if (stop_.expired()) return Outcome::Stopped;  // the deadline came while the cap filled: it is what stopped us
      const Tree* full = a->nodes.size() >= cfg_.max_nodes ? a : b;
      out_.message = std::string("node cap reached without connecting the trees (the ") +
                     (full == &from_start ? "start" : "goal") + " tree grew to " + std::to_string(full->nodes.size()) +
                     " nodes, the cap per tree)";
      return Outcome::NodeCap;
    }
    const Vec3 x = sample();
    // After a first route: a sample outside the prolate spheroid with foci start and goal and
    // transverse diameter best_length cannot lie on a shorter route (informed sampling's bound,
    // Gammell et al.), so it is rejected before any obstacle query or tree search. Both roots are
    // foci and the spheroid is convex, so the candidate's trees stay inside it.
    if (candidate > 0 && (x - problem_.start_W).norm() + (x - problem_.goal_W).norm() >= best_length_) {
      ++out_.rejected;
      continue;
    }
    // Alg. 2's test towards this tree's target, lazily: U >= U_att, so a sample whose attractive
    // term alone is not below U(X_new) is rejected without an obstacle query. Eq. 5 in full is
    // evaluated only once the extension's segment is known to be free: the sample is kept iff both
    // pass, so the order changes no decision, and in clutter most extensions are blocked (at
    // 10,000 obstacles a segment check costs a third of an Eq. 5 sum).
    const bool test = a->failures < cfg_.max_rejections;
    if (test && attractivePotential((x - a->target).norm(), cfg_.potential) >= a->u_last) {
      ++a->failures;
      ++out_.rejected;
      continue;
    }
    const Tree& grower = *a;
    int grown = -1;
    const Extend grow = extend(*a, x, retry_, grown, -1, [&] { return !test || potential(x, grower.target) < grower.u_last; });
    if (grow == Extend::Trapped || grow == Extend::Rejected) {
      ++a->failures;
      if (grow == Extend::Rejected) ++out_.rejected;
      continue;
    }
    a->failures = 0;
    a->u_last = potential(a->nodes[static_cast<size_t>(grown)], a->target);
    const Vec3 x_new = a->nodes[static_cast<size_t>(grown)];
    int reached = -1;
    bool deadline = false;
    const bool met = connectOther(*b, x_new, reached, deadline);
    if (deadline && !met) return Outcome::Stopped;
    if (!met) continue;
    keepRoute(*a, grown, *b, reached, from_start, from_goal);
    return Outcome::Connected;
  }
}

GlobalPath ConnectSearch::run() {
  if (straightLineFree()) return std::move(out_);
  bool stopped = false;
  for (int candidate = 0; candidate < cfg_.candidates && !stopped && !out_of_extra_; ++candidate) {
    Tree from_start, from_goal;
    from_start.target = problem_.goal_W;
    from_goal.target = problem_.start_W;
    from_start.add(problem_.start_W, -1);
    from_goal.add(problem_.goal_W, -1);
    from_start.u_last = potential(problem_.start_W, problem_.goal_W);
    from_goal.u_last = potential(problem_.goal_W, problem_.start_W);
    const Outcome outcome = searchCandidate(candidate, from_start, from_goal);
    if (outcome == Outcome::Stopped) stopped = true;
    if (outcome == Outcome::OutOfExtra) out_of_extra_ = true;
    const bool connected = outcome == Outcome::Connected;
    if (connected && candidate == 0 && !good_enough_ && cfg_.roadmap_iterations_factor > 0.0 &&
        first_samples_ > cfg_.roadmap_min_iterations) {
      if (!roadmapPhase(from_start, from_goal)) stopped = true;
      break;  // the roadmap stands for the extra candidates
    }
    if (!connected && out_.candidates == 0) keepPartial(from_start);
    if (!connected) break;  // the stop condition, the node cap or the extra budget ended it
  }
  out_.iterations = iteration_ - first_iteration_;
  if (out_.candidates > 0) {
    out_.status = PlanStatus::Exact;
    out_.message.clear();
    return std::move(out_);
  }
  out_.status = stopped ? PlanStatus::Timeout : PlanStatus::Infeasible;
  if (stopped) out_.message = "stop condition reached before the trees connected";
  for (const Vec3& p : partial_) out_.path.push_back({p, Stage::Irrt});
  out_.path.front().stage = Stage::Start;
  return std::move(out_);
}

}  // namespace

GlobalPath potentialConnect(const PlanningProblem& problem, const ConnectConfig& cfg, const StopCondition& stop,
                            std::uint64_t first_iteration) {
  return ConnectSearch(problem, cfg, stop, first_iteration).run();
}

}  // namespace gapf::planning::detail
