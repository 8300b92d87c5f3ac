// The one declaration of every planner parameter (params.hpp): key, range, doc. The order of the
// lines is the order the JSON reader checks them in.
#include "gapf/planning/params.hpp"

#include "gapf/planning/planners.hpp"

#include <sstream>

namespace gapf::planning {

void visitParams(ParamVisitor& v, PotentialConfig& c) {
  v("k_att", c.k_att, kPositive, "attractive gain k_att (Eq. 1, 3), Table 3");
  v("k_rep", c.k_rep, kPositive, "repulsive gain k_rep (Eq. 8), Table 3");
  v("c", c.c, kPositive, "potential constant c (Eq. 1, 8), Table 3");
  v("min_distance", c.min_distance, kPositive, "[m] d(X, X_t) is clamped to at least this before 1/d (ours)");
  v("goal_weighting", c.goal_weighting, "Eq. 9 goal-distance weighting phi");
}

void visitParams(ParamVisitor& v, ApfConfig& c) {
  visitParams(v, c.potential);
  v("step", c.step, kPositive, "[m] step L, Table 3");
  v("max_steps", c.max_steps, kNonNegative, "hard cap on path points (ours)");
  v("min_force", c.min_force, kPositive, "local minimum when |F_all| is below this (ours)");
  v("stall_window", c.stall_window, kAtLeastOne, "steps over which progress is measured (ours)");
  v("stall_fraction", c.stall_fraction, kPositive,
    "local minimum when the net displacement over stall_window steps is below stall_fraction * stall_window * step (ours)");
  v("direction_weighting", c.direction_weighting, "Eq. 13 direction weighting (IAPF, G-APF)");
  v("angle_small", c.angle_small, kPositive, "[rad] Eq. 13: (m, m') = (m_small, 1 - m_small) up to this angle (pi/6)");
  v("angle_large", c.angle_large, kPositive, "[rad] Eq. 13: m_medium up to this angle, m_large above (pi/3)");
  v("m_small", c.m_small, kPositive, "Eq. 13 weight m for small turns");
  v("m_medium", c.m_medium, kPositive, "Eq. 13 weight m for medium turns");
  v("m_large", c.m_large, kPositive, "Eq. 13 weight m for large turns");
  v("weighting_off_within", c.weighting_off_within, kAnyNumber,
    "[m] no direction weighting this close to the current target, where the walker would orbit it (ours)");
}

void visitParams(ParamVisitor& v, RrtConfig& c) {
  v("step", c.step, kPositive, "[m] tree step size (ours; Table 3's 0.2 m is the APF step)");
  v("goal_bias", c.goal_bias, kUnitInterval, "probability of sampling the goal itself (ours)");
  v("max_nodes", c.max_nodes, kNonNegative, "the search is infeasible past this many nodes (ours)");
  v("potential_guided", c.potential_guided, "Alg. 2 (IRRT): keep X_rand only if U(X_rand) < U(X_new)");
  v("max_rejections", c.max_rejections, kNonNegative,
    "Alg. 2: after this many consecutive iterations without a node, samples skip the potential test");
  visitParams(v, c.potential);
}

void visitParams(ParamVisitor& v, ConnectConfig& c) {
  v("range", c.range, Range{0.0, std::numeric_limits<double>::infinity(), false, "0: 20% of the bounds' longest side"},
    "[m] longest extension; 0 = 20% of the bounds' longest side");
  v("min_step", c.min_step, kPositive, "[m] no retried extension is shorter than this");
  v("short_step", c.short_step, Range{0.0, std::numeric_limits<double>::infinity(), false, "0: off"},
    "[m] a blocked extension is also retried this long (0 = off)");
  v("clearance_retry", c.clearance_retry, "retry a blocked extension within the near node's clearance sphere");
  v("max_rejections", c.max_rejections, kNonNegative, "consecutive failures before samples skip the potential test (rrt: 20)");
  v("candidates", c.candidates, kAtLeastOne, "global paths compared after shortcutting");
  v("extra_iterations_factor", c.extra_iterations_factor, kNonNegative,
    "the candidates after the first share this many times the first one's iterations");
  v("extra_candidates_max_iterations", c.extra_candidates_max_iterations, kNonNegative,
    "extra candidates only when the first took at most this many iterations (0 = no limit)");
  v("good_enough_ratio", c.good_enough_ratio, Range{1.0, std::numeric_limits<double>::infinity(), false, "1: always search"},
    "no extra candidate once the best is within this ratio of the straight-line distance");
  v("roadmap_iterations_factor", c.roadmap_iterations_factor, kNonNegative,
    "after a first route that took over roadmap_min_iterations samples, this many times its samples are drawn for a lazy roadmap over both trees (0 = off)");
  v("roadmap_min_iterations", c.roadmap_min_iterations, kNonNegative, "the roadmap phase only when the first route took more samples than this");
  v("roadmap_min_samples", c.roadmap_min_samples, kNonNegative, "the roadmap phase draws at least this many samples");
  v("roadmap_radius", c.roadmap_radius, kNonNegative, "[m] roadmap edges up to this long (checked lazily)");
  v("roadmap_neighbours", c.roadmap_neighbours, kNonNegative, "roadmap edges from a node to at most this many nearest nodes");
  v("roadmap_rounds", c.roadmap_rounds, kAtLeastOne, "the roadmap samples in this many rounds, each ending in the route search");
  v("max_nodes", c.max_nodes, kNonNegative, "per tree");
  visitParams(v, c.potential);
}

void visitParams(ParamVisitor& v, GapfConfig& c) {
  v("subgoal_spacing", c.subgoal_spacing, kPositive, "[m] global-path points are resampled at this before they serve as sub-goals");
  v("subgoal_lookahead", c.subgoal_lookahead, kPositive, "[m] the active sub-goal stays at least this far ahead (ours)");
  v.choice("global", c.global, {"connect", "irrt"}, "global stage: connect (ours) or irrt (Alg. 2)");
  v("fallback", c.fallback, "finish along the global path when the local stage fails (ours)");
  v("connect", c.connect, "the connect global stage");
  v("irrt", c.irrt, "the irrt global stage (Alg. 2)");
  v("iapf", c.iapf, "the local stage (IAPF)");
}

void visitParams(ParamVisitor& v, ApfPsoConfig& c) {
  v("particles", c.particles, kAtLeastOne, "swarm size (ours)");
  v("iterations", c.iterations, kNonNegative, "PSO iterations (ours)");
  v("inertia", c.inertia, kAnyNumber, "PSO inertia weight (Clerc-Kennedy)");
  v("cognitive", c.cognitive, kAnyNumber, "PSO cognitive weight");
  v("social", c.social, kAnyNumber, "PSO social weight");
  v.interval("k_att_range", c.k_att_min, c.k_att_max, kPositive, "search interval of k_att");
  v.interval("k_rep_range", c.k_rep_min, c.k_rep_max, kPositive, "search interval of k_rep");
  v.interval("rho_scale_range", c.rho_scale_min, c.rho_scale_max, kPositive, "search interval of the threat-distance scale s");
  v("smoothness_weight", c.smoothness_weight, kNonNegative, "[m per rad] fitness weight of the turning angles");
  v("failure_penalty", c.failure_penalty, kPositive, "[m] fitness added for a walk that does not reach the goal");
  v("apf", c.apf, "the walker whose coefficients are tuned");
}

void visitParams(ParamVisitor& v, ModRrtStarConfig& c) {
  v("step", c.step, kPositive, "[m] tree step size (ours)");
  v("goal_bias", c.goal_bias, kUnitInterval, "probability of sampling the goal (ours)");
  v("max_nodes", c.max_nodes, kNonNegative, "the search is infeasible past this many nodes");
  v("rewire_radius", c.rewire_radius, kPositive, "[m] neighbourhood of choose-parent and rewire (ours)");
  v("goal_radius", c.goal_radius, kPositive, "[m] nodes this close to the goal with a free segment are candidates (ours)");
  v("extra_iterations_factor", c.extra_iterations_factor, kNonNegative,
    "after the first solution, grow for this many times its iterations (ours)");
  v("min_extra_iterations", c.min_extra_iterations, kNonNegative, "... but at least this many");
  v("length_weight", c.length_weight, kUnitInterval, "choice within the Pareto front (objectives min-max normalised)");
  v("shortcut", c.shortcut, "Qi et al.'s shortcutting of the initial path");
}

void visitParams(ParamVisitor& v, PathProcessingConfig& c) {
  v("shortcut", c.shortcut, "greedy furthest-visible shortcutting, then elastic relaxation");
  v("smooth", c.smooth, "corner cutting (Chaikin) where the cut keeps the clearance");
  v("densify_spacing", c.densify_spacing, kPositive, "[m] the path is resampled at this before shortcutting");
  v("shortcut_rounds", c.shortcut_rounds, kAtLeastOne, "resample-and-shortcut rounds (stops early once no shorter)");
  v("relax_iterations", c.relax_iterations, kNonNegative, "vertex relaxation sweeps after the shortcut (0 = off)");
  v("smooth_iterations", c.smooth_iterations, kNonNegative, "corner-cutting rounds (ours)");
  v("min_corner_angle", c.min_corner_angle, kNonNegative, "[rad] corners turning less than this are left alone (ours)");
  v("clearance_margin", c.clearance_margin, kNonNegative, "[m] added to the safety radius for every new segment (ours)");
}

void validateParams(const ApfConfig& c, const std::string& owner) { checkParams(c, owner); }
void validateParams(const RrtConfig& c, const std::string& owner) { checkParams(c, owner); }
void validateParams(const GapfConfig& c, const std::string& owner) { checkParams(c, owner); }
void validateParams(const ApfPsoConfig& c, const std::string& owner) { checkParams(c, owner); }
void validateParams(const ModRrtStarConfig& c, const std::string& owner) { checkParams(c, owner); }
void validateParams(const PathProcessingConfig& c, const std::string& owner) { checkParams(c, owner); }

std::string parameterTableMarkdown() {
  PlannerConfigs defaults;
  std::ostringstream out;
  out << generatedTableNote("planning/src/params.cpp", "planning", "param_table");
  out << "| planner | config section | post-processing by default |\n|---|---|---|\n";
  const PathProcessingConfig off{};
  for (const PlannerEntry& e : plannerTable()) {
    const PathProcessingConfig& post = defaults.post.*e.post;
    std::string on;
    if (post.shortcut) on += "shortcut";
    if (post.smooth) on += std::string(on.empty() ? "" : " + ") + "smooth";
    if (on.empty()) on = "off";
    if (post.relax_iterations != off.relax_iterations) on += " (relax_iterations " + std::to_string(post.relax_iterations) + ")";
    out << "| `" << e.name << "` | `planners." << e.name << "` | " << on << " |\n";
  }
  out << "\n" << paramTableHeader("key (in `planners`)");
  for (const PlannerEntry& e : plannerTable()) {
    ParamTableWriter t(std::string(e.name) + ".");
    e.params(t, defaults);
    out << t.str();
  }
  PathProcessingConfig post{};
  ParamTableWriter t("<planner>.post.");
  visitParams(t, post);
  out << t.str();
  return out.str();
}

}  // namespace gapf::planning
