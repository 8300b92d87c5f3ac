#pragma once
// Configuration of every planner, with the paper's defaults (Table 3) or ours where the paper is
// silent (each marked "ours"). Each field's JSON key, range and doc are declared once, in
// params.cpp (params.hpp); JSON <-> Config lives only in json_adapter.hpp.
#include <cstdint>
#include <string>

namespace gapf::planning {

// Eq. 1-5, 8-12.
struct PotentialConfig {
  double k_att = 15.0;  // Table 3
  double k_rep = 10.0;  // Table 3
  double c = 1.0;       // Table 3
  // ours: d(X, X_t) is clamped to at least this before 1/d, so forces stay finite at contact.
  double min_distance = 1e-3;
  // Eq. 9 goal-distance weighting phi (IAPF and G-APF; plain APF has it off).
  bool goal_weighting = true;
};

// APF stepping and local-minimum detection (SPEC "APF stepping").
struct ApfConfig {
  PotentialConfig potential{.goal_weighting = false};
  double step = 0.2;                // L [m], Table 3
  std::uint64_t max_steps = 20000;  // ours: hard cap on path points
  // Local minimum (ours): |F_all| below this, or ...
  double min_force = 1e-6;
  // ... less than `stall_fraction * stall_window * step` net displacement over the last
  // `stall_window` steps.
  int stall_window = 20;
  double stall_fraction = 0.25;
  // Eq. 13 direction weighting (IAPF, G-APF).
  bool direction_weighting = false;
  double angle_small = 0.5235987755982988;   // pi/6
  double angle_large = 1.0471975511965976;   // pi/3
  double m_small = 0.5;   // (m, m') = (0.5, 0.5) when da <= pi/6
  double m_medium = 0.7;  // (0.7, 0.3) when pi/6 < da <= pi/3
  double m_large = 0.9;   // (0.9, 0.1) above
  // ours: no weighting within this distance of the current target, where the blend's turning
  // circle would make the walker orbit the target instead of reaching it.
  double weighting_off_within = 3.0;
};

inline ApfConfig defaultIapfConfig() {
  ApfConfig c;
  c.potential.goal_weighting = true;
  c.direction_weighting = true;
  return c;
}

// Alg. 1 and Alg. 2.
struct RrtConfig {
  double step = 1.0;               // ours: StepSize of the tree (Table 3's 0.2 m is the APF step)
  double goal_bias = 0.05;         // ours: probability of sampling the goal itself
  std::uint64_t max_nodes = 200000;  // ours: the search is infeasible past this many nodes
  // Alg. 2 only (IRRT): keep X_rand only if U(X_rand) < U(X_new); after `max_rejections`
  // consecutive iterations that added no node (rejected or collided), samples skip the test until
  // a node is added, so the planner stays probabilistically complete (SPEC "IRRT").
  bool potential_guided = false;
  int max_rejections = 20;
  PotentialConfig potential{};
};

inline RrtConfig defaultIrrtConfig() {
  RrtConfig c;
  c.potential_guided = true;
  return c;
}

// G-APF's own global stage ("connect", ours, beyond Alg. 2; planning/README.md "G-APF's global
// stage"): potential-guided bidirectional RRT-Connect. Each tree keeps Alg. 2's test, a sample
// is kept only if its potential towards the tree's target (the goal for the start tree, the
// start for the goal tree) is below that of the tree's last new node, evaluated lazily: the
// attractive term alone (a lower bound, U_rep >= 0) rejects most samples without an obstacle
// query. Extensions are up to `range` long with exact segment checks; a blocked one is trapped,
// as in RRT-Connect, unless a retry (clearance_retry, short_step) is on. The other tree then
// connects greedily. Up to `candidates` global paths are grown (the RNG runs on, so they differ)
// and the shortest after a greedy shortcut is kept as the guide.
struct ConnectConfig {
  double range = 0.0;           // [m] longest extension; 0 = 20% of the bounds' longest side
  // [m] a blocked extension is retried within the near node's clearance sphere, and with
  // short_step > 0 also this long (IRRT's 1 m is the natural choice). Off by default: measured
  // (50 seeds) it halves the global stage's time at 10,000 obstacles but lengthens G-APF's
  // paper-complex paths from 44.7 to 45.6 m (planning/README.md).
  double short_step = 0.0;
  // Retry a blocked extension within the near node's clearance sphere (the step that adapts to
  // the clearance). Off by default (measured, planning/README.md): in voxel mazes the
  // retries fill the trees with short steps along walls (global stage 4x slower on the generated
  // maze), and on the SPEC worlds it bought 0.75 m of paper-complex mean length for 1.3-1.6x time.
  bool clearance_retry = false;
  double min_step = 0.2;        // [m] no retry is shorter than this
  int max_rejections = 3;       // consecutive failures before samples skip the test (RrtConfig: 20; measured, planning/README.md)
  int candidates = 2;           // global paths compared after shortcutting (2 with the informed bound; planning/README.md)
  // The candidates after the first share a budget of this many times the iterations (samples)
  // the first took; one that runs out ends the search with the best so far. Bounds the extra
  // cost in worlds where connecting is hard (voxel mazes), by counts, so runs stay deterministic.
  double extra_iterations_factor = 3.0;
  // Extra candidates are searched only when the first took at most this many iterations: where
  // the trees connect in a few hundred samples (open clutter, the SPEC worlds) more route classes
  // are cheap; where the first took more (2,500-3,900 at 10,000 random obstacles, 10^4-10^5 in
  // voxel mazes) the extras would triple the global stage's time for a shorter guide. 0 = no
  // limit. Counts, so runs stay deterministic.
  std::uint64_t extra_candidates_max_iterations = 1000;
  // Satisficing, as OMPL's cost threshold: no extra candidate is searched once the best one is
  // within this ratio of the start-goal distance (no route can be shorter than the straight line,
  // so at most this much is left to gain). 1 = always search.
  double good_enough_ratio = 1.25;
  // The roadmap phase (ours; planning/README.md "The roadmap phase"), for worlds where the first
  // candidate took more than `roadmap_min_iterations` samples (rooms and narrow doors, where the
  // route, i.e. which doors the two trees met through, sets the length and the post-processing
  // cannot change it). It draws roadmap_iterations_factor x the first candidate's samples (at
  // least roadmap_min_samples) in the informed bound of the first route and keeps the free ones;
  // the route is then the shortest over the roadmap of both trees' nodes and these samples (tree
  // edges, the link where the trees met, and edges to each node's `roadmap_neighbours` nearest
  // nodes within `roadmap_radius`, checked lazily: lazy PRM with A*). It stands for the extra
  // candidates. roadmap_iterations_factor 0 = off. Counts, so runs stay deterministic.
  double roadmap_iterations_factor = 0.45;
  std::uint64_t roadmap_min_iterations = 5000;
  std::uint64_t roadmap_min_samples = 20000;
  double roadmap_radius = 10.0;  // [m]
  int roadmap_neighbours = 12;
  // The samples in this many rounds, each ending in the route search, so that the next round
  // samples inside the bound of the route found.
  int roadmap_rounds = 1;
  std::uint64_t max_nodes = 200000;  // per tree
  PotentialConfig potential{};
};

// Alg. 3: IRRT global path, then IAPF with sub-goals from it.
struct GapfConfig {
  // "connect" (ours, the default: ConnectConfig above) or "irrt" (Alg. 2 as the paper has it).
  std::string global = "connect";
  ConnectConfig connect{};
  // ours (SPEC "Sub-goals"): when the local stage fails although the global stage found a path,
  // finish along the global path (reported as PlanStatistics::fallback_used). Off: the local
  // stage's failure is the result (status local_minimum), which measures IAPF + Alg. 3 alone.
  bool fallback = true;
  RrtConfig irrt = defaultIrrtConfig();
  ApfConfig iapf = defaultIapfConfig();
  // Global-path points are resampled at this spacing before they serve as sub-goals (ours).
  double subgoal_spacing = 0.5;
  // ours: while following sub-goals, the active one stays at least this far ahead of the UAV.
  double subgoal_lookahead = 1.5;
};

// APF-PSO (the paper's ref [43]; baselines.hpp): particle swarm optimisation
// of the APF coefficients k_att, k_rep and a threat-distance scale s (rho_i -> s * rho_i); each
// particle is one APF walk, fitness = length + smoothness_weight * (sum of turning angles), a walk
// that does not reach the goal scores failure_penalty + its length + 10 x its remaining distance.
struct ApfPsoConfig {
  ApfConfig apf{};       // the walker whose coefficients are tuned: plain APF (Eq. 1-5) by default
  int particles = 8;     // ours (ref [43] gives no sizes)
  int iterations = 6;    // ours
  double inertia = 0.729;   // ours: Clerc-Kennedy constriction values
  double cognitive = 1.494;
  double social = 1.494;
  double k_att_min = 1.0, k_att_max = 30.0;     // ours: search box around Table 3's 15
  double k_rep_min = 1.0, k_rep_max = 40.0;     // ours: around Table 3's 10
  double rho_scale_min = 0.5, rho_scale_max = 3.0;  // ours: "obstacle impact area"
  double smoothness_weight = 1.0;   // [m per rad of turning]
  double failure_penalty = 1000.0;  // [m]
};

// MOD-RRT* (ref [44], Qi et al. 2020), static part: RRT* (choose-parent and rewire by length)
// grown past its first solution; the goal connection is chosen among candidates by Pareto
// dominance over (length, smoothness), then the path is shortcut (the paper's own step).
struct ModRrtStarConfig {
  double step = 1.0;              // ours: as RRT
  double goal_bias = 0.05;        // ours: as RRT
  std::uint64_t max_nodes = 200000;
  double rewire_radius = 2.5;     // ours: fixed neighbourhood for choose-parent and rewire [m]
  double goal_radius = 2.0;       // ours: tree nodes this close to the goal with a free segment are candidates
  // ours: after the first solution the tree keeps growing for this many times the iterations that
  // first solution took (at least min_extra_iterations), gathering more candidates.
  double extra_iterations_factor = 0.5;
  std::uint64_t min_extra_iterations = 300;
  double length_weight = 0.5;     // choice within the Pareto front (objectives min-max normalised)
  bool shortcut = true;           // Qi et al.'s shortcutting of the initial path
};

// Path post-processing (path_processing.hpp), an option of every planner, applied to the returned
// path by the factory's decorator. Both steps only ever shorten the path and check every new
// segment with CollisionWorld::isSegmentFree at safety radius + clearance_margin.
struct PathProcessingConfig {
  bool shortcut = false;  // greedy furthest-visible shortcutting, then elastic relaxation
  bool smooth = false;    // corner cutting (Chaikin) where the cut keeps the clearance
  // ours: these three trade length for time; on the SPEC worlds 1.0 m / 6 / 10 gives paths within
  // 0.1% of 0.5 m / 10 / 30 at a tenth of the time (tools/bench/RESULTS.md).
  double densify_spacing = 1.0;  // [m] the path is resampled at this before shortcutting
  int shortcut_rounds = 6;       // resample-and-shortcut rounds (stops early once no shorter)
  int relax_iterations = 10;     // vertex relaxation sweeps after the shortcut (0 = off)
  int smooth_iterations = 3;     // ours: corner-cutting rounds
  double min_corner_angle = 0.05;  // ours [rad]: corners turning less than this are left alone
  double clearance_margin = 1e-3;  // ours [m]: so that rounding never lets a new segment breach the radius
};

inline PathProcessingConfig defaultGapfPathProcessing() {
  PathProcessingConfig c;
  c.shortcut = true;
  c.smooth = true;
  // Measured (planning/README.md): 3 relaxation sweeps instead of 10 halve G-APF's
  // post-processing time on paper-complex for +0.06 m of mean length (45.29 -> 45.35 m).
  c.relax_iterations = 3;
  return c;
}

// Post-processing per planner; the planner table (planners.hpp) names each planner's member here.
// These initialisers are the post-processing defaults: off, except G-APF's.
struct PathProcessingConfigs {
  PathProcessingConfig apf{}, iapf{}, rrt{}, irrt{};
  PathProcessingConfig gapf = defaultGapfPathProcessing();
  PathProcessingConfig apf_pso{}, mod_rrt_star{};
};

struct PlannerConfigs {
  ApfConfig apf{};
  ApfConfig iapf = defaultIapfConfig();
  RrtConfig rrt{};
  RrtConfig irrt = defaultIrrtConfig();
  GapfConfig gapf{};
  ApfPsoConfig apf_pso{};
  ModRrtStarConfig mod_rrt_star{};
  PathProcessingConfigs post{};
};

}  // namespace gapf::planning
