// APF-PSO (ref [43]): particle swarm optimisation of the APF coefficients; tools/bench/README.md
// "Baselines" documents what is ours.
#include "apf_stepper.hpp"
#include "gapf/planning/baselines.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/required_queries.hpp"
#include "random.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gapf::planning {

double turningAngleSum(const std::vector<Waypoint>& path) {
  double sum = 0.0;
  for (size_t i = 2; i < path.size(); ++i) {
    const Vec3 a = path[i - 1].p_W - path[i - 2].p_W;
    const Vec3 b = path[i].p_W - path[i - 1].p_W;
    const double na = a.norm(), nb = b.norm();
    if (na < 1e-12 || nb < 1e-12) continue;
    sum += std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
  }
  return sum;
}

namespace {

// The world as the APF sees it with every threat distance rho_i (Eq. 7) scaled by `scale`: the
// "obstacle impact area" PSO tunes. Collision queries are passed through unchanged (the required
// ones; the optional ones take their defaults).
class ScaledThreatWorld final : public world::RequiredQueriesOf {
 public:
  ScaledThreatWorld(const World& world, double scale) : RequiredQueriesOf(world), scale_(scale) {}
  void nearObstacles(const Vec3& p, double range, std::vector<NearObstacle>& out) const override {
    RequiredQueriesOf::nearObstacles(p, range, out);
    for (NearObstacle& o : out) o.threat_distance *= scale_;
  }
  double maxThreatDistance() const override { return RequiredQueriesOf::maxThreatDistance() * scale_; }

 private:
  double scale_;
};

constexpr int kDims = 3;  // k_att, k_rep, threat scale
using Vec = std::array<double, kDims>;

struct Evaluation {
  double fitness = std::numeric_limits<double>::infinity();
  PlanStatus status = PlanStatus::LocalMinimum;
  std::string message;
  std::vector<Waypoint> path;
  std::uint64_t direction_corrections = 0;
};

}  // namespace

ApfPsoPlanner::ApfPsoPlanner(const ApfPsoConfig& cfg) : cfg_(cfg) {
  validateParams(cfg_, "apf_pso");  // the ranges declared in params.cpp
}

PlanResult ApfPsoPlanner::solve(const PlanningProblem& problem, const StopCondition& stop) {
  history_.clear();
  return detail::solveTimed(problem, "apf_pso", [&](const World& world) { return search(problem, world, stop); });
}

PlanResult ApfPsoPlanner::search(const PlanningProblem& problem, const World& world, const StopCondition& stop) {
  const Stage stage = cfg_.apf.potential.goal_weighting || cfg_.apf.direction_weighting ? Stage::Iapf : Stage::Apf;
  const Vec lo{cfg_.k_att_min, cfg_.k_rep_min, cfg_.rho_scale_min};
  const Vec hi{cfg_.k_att_max, cfg_.k_rep_max, cfg_.rho_scale_max};

  std::uint64_t iteration = 0;  // APF steps over every evaluation: the stop condition's count
  bool stopped = false;
  // One APF walk with the particle's coefficients (ApfStepper::walk, as in ApfPlanner).
  auto evaluate = [&](const Vec& x) {
    ApfConfig c = cfg_.apf;
    c.potential.k_att = x[0];
    c.potential.k_rep = x[1];
    const ScaledThreatWorld scaled(world, x[2]);
    detail::ApfStepper walker(scaled, c, problem.safety_radius, problem.start_W);
    const detail::WalkEnd end = walker.walk(problem.goal_W, stage, c.max_steps, stop, iteration);
    if (end == detail::WalkEnd::Stopped) stopped = true;
    Evaluation e;
    e.status = detail::statusOf(end);
    // Which local minimum does not matter here: the swarm's message names the coefficients.
    const bool minimum = e.status == PlanStatus::LocalMinimum && end != detail::WalkEnd::StepCap;
    e.message = minimum ? "local minimum" : detail::messageOf(end);
    e.path = std::move(walker.path());
    e.direction_corrections = walker.directionCorrections();
    const double length = pathLength(e.path);
    // Fitness (ref [30]/[43]): path length and smoothness; a walk that fails scores badly, and
    // the less so the closer it got, so the swarm has a gradient towards reaching the goal.
    e.fitness = e.status == PlanStatus::Exact
                    ? length + cfg_.smoothness_weight * turningAngleSum(e.path)
                    : cfg_.failure_penalty + length + 10.0 * (e.path.back().p_W - problem.goal_W).norm();
    return e;
  };

  detail::Random rng(problem.seed);
  const int n = cfg_.particles;
  std::vector<Vec> x(static_cast<size_t>(n)), v(static_cast<size_t>(n)), pbest(static_cast<size_t>(n));
  std::vector<double> pbest_f(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < kDims; ++d) {
      // Ours: particle 0 starts at Table 3's coefficients (scale 1), so the swarm never does worse
      // than the untuned APF; the others uniformly in the search box.
      const double def = d == 0 ? cfg_.apf.potential.k_att : d == 1 ? cfg_.apf.potential.k_rep : 1.0;
      x[static_cast<size_t>(i)][static_cast<size_t>(d)] =
          i == 0 ? std::clamp(def, lo[static_cast<size_t>(d)], hi[static_cast<size_t>(d)]) : rng.uniform(lo[static_cast<size_t>(d)], hi[static_cast<size_t>(d)]);
      const double span = hi[static_cast<size_t>(d)] - lo[static_cast<size_t>(d)];
      v[static_cast<size_t>(i)][static_cast<size_t>(d)] = rng.uniform(-0.2 * span, 0.2 * span);
    }

  Evaluation best;
  Vec gbest = x[0];
  std::uint64_t evaluations = 0;
  auto consider = [&](int i) {
    Evaluation e = evaluate(x[static_cast<size_t>(i)]);
    ++evaluations;
    if (e.fitness < pbest_f[static_cast<size_t>(i)]) {
      pbest_f[static_cast<size_t>(i)] = e.fitness;
      pbest[static_cast<size_t>(i)] = x[static_cast<size_t>(i)];
    }
    // A walk cut short by the stop condition never becomes the answer unless nothing else exists.
    if (e.fitness < best.fitness || best.path.empty()) {
      if (!(e.status == PlanStatus::Timeout && !best.path.empty())) {
        gbest = x[static_cast<size_t>(i)];
        best = std::move(e);
      }
    }
  };
  for (int i = 0; i < n && !stopped; ++i) consider(i);
  if (!stopped) history_.push_back(best.fitness);
  for (int it = 0; it < cfg_.iterations && !stopped; ++it) {
    for (int i = 0; i < n && !stopped; ++i) {
      Vec& xi = x[static_cast<size_t>(i)];
      Vec& vi = v[static_cast<size_t>(i)];
      for (size_t d = 0; d < kDims; ++d) {
        const double span = hi[d] - lo[d];
        vi[d] = cfg_.inertia * vi[d] + cfg_.cognitive * rng.uniform() * (pbest[static_cast<size_t>(i)][d] - xi[d]) +
                cfg_.social * rng.uniform() * (gbest[d] - xi[d]);
        vi[d] = std::clamp(vi[d], -0.5 * span, 0.5 * span);
        xi[d] += vi[d];
        if (xi[d] < lo[d] || xi[d] > hi[d]) {
          xi[d] = std::clamp(xi[d], lo[d], hi[d]);
          vi[d] = 0.0;  // absorbing walls
        }
      }
      consider(i);
    }
    if (!stopped) history_.push_back(best.fitness);
  }

  PlanResult result;
  result.status = stopped && best.status != PlanStatus::Exact ? PlanStatus::Timeout : best.status;
  result.path = std::move(best.path);
  if (result.status == PlanStatus::Exact) result.path.back().stage = Stage::Goal;
  char buf[160];
  std::snprintf(buf, sizeof buf, "best of %llu APF walks: k_att %.3g, k_rep %.3g, threat scale %.3g",
                static_cast<unsigned long long>(evaluations), gbest[0], gbest[1], gbest[2]);
  result.message = result.status == PlanStatus::Exact ? std::string(buf)
                   : result.status == PlanStatus::Timeout ? "stop condition reached; " + std::string(buf)
                                                          : "no particle reached the goal (" + best.message + "); " + buf;
  result.stats.iterations = iteration;
  result.stats.direction_corrections = best.direction_corrections;
  return result;
}

}  // namespace gapf::planning
