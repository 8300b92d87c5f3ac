#pragma once
// Worlds shared by the planning tests: the SPEC's two scenarios (data/scenarios), a loop over
// them and seeds, and a small open world with obstacles beside the straight line.
#include "gapf/planning/json_adapter.hpp"
#include "gapf/world/primitive_world.hpp"
#include "gapf/planning/scenario.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gapf::testing {

inline planning::Scenario loadSpecScenario(const std::string& name) {
  return planning::loadScenario(std::string(GAPF_SOURCE_DIR) + "/data/scenarios/" + name + ".json");
}

// fn(name, scenario, problem) for paper-simple and paper-complex, seeds 1..seeds each; the
// problem is the scenario's on its primitive world (alive for the call).
template <class Fn>
void forEachSpecWorldAndSeed(std::uint64_t seeds, Fn&& fn) {
  for (const char* name : {"paper-simple", "paper-complex"}) {
    const planning::Scenario s = loadSpecScenario(name);
    const world::PrimitiveWorld world(s.bounds, s.obstacles, s.threat);
    for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
      planning::PlanningProblem problem = s.problem(world);
      problem.seed = seed;
      fn(name, s, problem);
    }
  }
}

// In a 20 m cube: a tree, a pole and a building beside, not on, the line from (1, 1, 1) to
// (18, 17, 12).
inline const gapf::Aabb kOpenWorldBounds{Vec3::Zero(), Vec3::Constant(20.0)};
inline std::vector<gapf::Obstacle> openWorldObstacles() {
  using gapf::Shape;
  return {
      {.id = "t1", .shape = Shape::Sphere, .cls = ObstacleClass::Tree, .confidence = 0.9, .p_W = Vec3(6, 9, 4), .radius = 1.2},
      {.id = "p1", .shape = Shape::Column, .cls = ObstacleClass::Pole, .confidence = 0.8, .p_W = Vec3(12, 7, 0), .radius = 0.4, .height = 15},
      {.id = "b1", .shape = Shape::Box, .cls = ObstacleClass::Building, .confidence = 0.95, .p_W = Vec3(15, 16, 3), .half_extents = Vec3(1.5, 1.5, 3)},
  };
}

}  // namespace gapf::testing
