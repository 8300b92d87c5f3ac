#pragma once
// gapf-bench internals: benchmark scenarios (SPEC worlds, seeded random worlds, Moving AI voxel
// problems), OMPL planners behind the same World, trials (optionally in forked worker processes)
// and the report (CSV, Markdown, PNG).
#include "gapf/planning/config.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/planning/planner.hpp"
#include "voxel_grid.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

namespace gapf::bench {

using gapf::Aabb;
using gapf::Obstacle;

// Independent oracle for voxel worlds: the blocked voxels as a hash set and the distance to their
// cubes computed here (not by VoxelWorld).
class VoxelOracle {
 public:
  VoxelOracle(Eigen::Vector3i size, const std::vector<Eigen::Vector3i>& blocked, double resolution);
  // Distance from p to the nearest blocked cube, searched up to `range` (returns range if none).
  double clearance(const Vec3& p, double range) const;
  const Eigen::Vector3i& size() const { return size_; }

 private:
  std::uint64_t key(int x, int y, int z) const;
  Eigen::Vector3i size_;
  double res_;
  std::unordered_set<std::uint64_t> blocked_;
};

struct BenchScenario {
  std::string name;
  std::string kind;  // "spec", "random", "movingai"
  std::shared_ptr<const planning::World> world;
  std::vector<Obstacle> obstacles;            // primitive worlds: the independent check's input
  std::shared_ptr<const VoxelOracle> voxels;  // voxel worlds: the independent check's input
  Aabb bounds;
  Vec3 start_W = Vec3::Zero();
  Vec3 goal_W = Vec3::Zero();
  double safety_radius = 0.3;
  planning::PlannerConfigs configs{};
  double optimal_length = 0.0;  // [m] Moving AI's optimal grid length; 0 when unknown
  std::size_t obstacle_count = 0;
};

// The SPEC's gapf.scenario files.
BenchScenario loadSpecScenario(const std::filesystem::path& file);

// Seeded random worlds (README.md): bounds 60 x 60 x 20 m, start (1, 1, 1), goal (59, 59, 19);
// spheres (trees) and columns (poles, signs, buildings) in equal numbers, sized so that, inflated
// by the 0.3 m safety radius, they fill `fill` of the volume whatever their number (the scaling
// table varies the count, not the free fraction of configuration space); none within safety
// radius + 1 m of the start or the goal.
BenchScenario makeRandomScenario(std::size_t obstacles, std::uint64_t seed = 1, double fill = 0.04);

// Up to `max_problems` problems of a Moving AI .3dscen, spread evenly over the file (later
// problems are longer), on the map it names; 1 voxel = `resolution` m, safety radius 0.3 voxel.
std::vector<BenchScenario> loadMovingAiScenarios(const std::filesystem::path& scen, std::size_t max_problems, double resolution = 1.0);

// Seeded generated voxel worlds like Moving AI's (README.md "Generated voxel worlds"): "maze"
// (rooms with doors and narrow windows on stacked floors with stairwells, 33 x 33 x 13),
// "forest" (dense columns with canopies, 40 x 40 x 12) or "halls" (voxel_grid.hpp HallsConfig:
// halls, doors, corridors, pillars and shafts over three storeys, 200 x 200 x 36); `problems`
// start/goal voxel pairs, each with its optimal 26-connected grid length from an A* (no corner
// cutting), 1 voxel = 1 m.
std::vector<BenchScenario> makeVoxelMazeScenarios(const std::string& kind, std::size_t problems, std::uint64_t seed = 1);
// The scenarios of any grid: kind names them ("<kind>-<seed>#<problem>"), the seed picks the
// problems (pickVoxelProblems).
std::vector<BenchScenario> makeVoxelGridScenarios(const VoxelGrid& g, const std::string& kind, std::size_t problems,
                                                  std::uint64_t seed);
// The same map and problems as files: <dir>/voxel-<kind>-<seed>.3dmap and .3dscen (Moving AI's
// format, so `gapf plan` and --movingai read them), written atomically.
void writeVoxelMazeFiles(const std::string& kind, std::size_t problems, std::uint64_t seed, const std::filesystem::path& dir);

struct PathCheck {
  bool ok = false;
  double min_clearance = 0.0;
};
// The independent check: in bounds and at least the safety radius from every surface, sampled
// densely along every segment.
PathCheck checkPath(const BenchScenario& s, const std::vector<planning::Waypoint>& path);

// OMPL planners through the scenario's World (StateValidityChecker -> World::isFree,
// MotionValidator -> World::isSegmentFree, both with the safety radius).
std::vector<std::string> omplPlannerNames();  // "ompl-rrtconnect", "ompl-rrtconnect+simplify", ...
bool isAnytime(const std::string& ompl_name);  // RRT*, Informed RRT*, BIT*: they use the whole budget
// cpu_time: the limit is the thread's CPU time (as the bench's --cpu-time timing), not wall time,
// so that a loaded machine does not shorten an anytime planner's budget.
planning::PlanResult solveOmpl(const std::string& name, const BenchScenario& s, std::uint64_t seed, double time_limit_s,
                               bool cpu_time = false);

struct BenchOptions {
  double time_limit_s = 10.0;      // our planners and RRTConnect: give up after this
  double anytime_budget_s = 1.0;   // RRT*, Informed RRT*, BIT*: fixed budget
  bool cpu_time = false;           // time trials by the worker thread's CPU clock, not the wall clock
};

struct TrialRecord {
  std::string scenario;
  std::string planner;
  std::uint64_t seed = 0;
  std::string status;
  bool success = false;      // exact status and the independent check passed
  bool collision_free = false;
  bool error = false;        // the planner threw (status "error")
  double seconds = 0.0;
  double length = 0.0;
  double clearance = 0.0;    // independent minimum clearance
  double optimal = 0.0;      // Moving AI optimal length [m]
  std::size_t obstacles = 0;
};

struct Task {
  std::size_t scenario = 0;
  std::string planner;
  std::uint64_t seed = 1;
};

TrialRecord runTrial(const BenchScenario& s, const std::string& planner, std::uint64_t seed, const BenchOptions& opt);
// Runs every task; with jobs > 1 in forked worker processes (OMPL's random seed is per process,
// see README.md), results in task order.
std::vector<TrialRecord> runTasks(const std::vector<BenchScenario>& scenarios, const std::vector<Task>& tasks,
                                  const BenchOptions& opt, int jobs, bool progress);

struct Summary {
  std::string scenario, planner;
  std::size_t trials = 0, successes = 0, collision_free = 0, obstacles = 0;
  double t_min = 0, t_avg = 0, t_median = 0, t_max = 0;  // over all trials [s]
  double length_avg = 0;     // over successful trials [m]
  double clearance_min = 0;  // over successful trials [m]
  double optimal_ratio = 0;  // Moving AI: mean length / optimal over successes
};
std::vector<Summary> summarise(const std::vector<TrialRecord>& records);

std::string trialsCsv(const std::vector<TrialRecord>& records);
std::string summaryCsv(const std::vector<Summary>& summaries);
std::string summaryMarkdown(const std::vector<Summary>& summaries, const std::string& header_note);
// Fig. 10/14-style chart for one scenario: average time bars with min/max whiskers (log scale),
// and average length bars. PNG bytes.
std::vector<unsigned char> chartPng(const std::vector<Summary>& summaries, const std::string& scenario);

}  // namespace gapf::bench
