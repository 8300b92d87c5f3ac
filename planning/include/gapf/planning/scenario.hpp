#pragma once
// A planning scenario: the world, the start and goal, and every parameter of the run.
// File format: JSON "gapf.scenario" version 1, documented in planning/README.md; read and written
// only by json_adapter.hpp.
#include "gapf/common/obstacle_class.hpp"
#include "gapf/planning/config.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/planning/planner.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gapf::planning {

struct MapSource {
  std::filesystem::path file;  // .3dmap (Moving AI) or .bt (OctoMap); relative to the scenario file
  double resolution = 1.0;     // metres per voxel for .3dmap
  ObstacleClass cls = ObstacleClass::Building;
  double confidence = 1.0;
};

struct StopConfig {
  double time_limit_s = 10.0;
  std::uint64_t max_iterations = 2'000'000;
  StopCondition make() const;
};

struct Scenario {
  std::string name;
  Aabb bounds;
  Vec3 start_W = Vec3::Zero();
  Vec3 goal_W = Vec3::Zero();
  double safety_radius = kDefaultSafetyRadiusM;
  std::uint64_t seed = 1;
  ThreatConfig threat{};
  std::vector<Obstacle> obstacles;
  std::optional<MapSource> map;  // when set, the world is a voxel map instead of primitives
  std::string planner = "gapf";
  PlannerConfigs planners{};
  StopConfig stop{};

  PlanningProblem problem(const World& world) const {
    return PlanningProblem{&world, &world, start_W, goal_W, safety_radius, seed};
  }
};

// Builds the world the scenario describes (primitive, or voxel from its map file).
std::unique_ptr<World> makeWorld(const Scenario& scenario);

}  // namespace gapf::planning
