// Plans through a small primitive world with the planner factory, using gapf only through its
// installed headers and exported CMake targets (tools/setup/check-install.sh builds and runs it).
// Prints the status; exits 0 only for an exact path.
#include "gapf/detect/class_map.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"

#include <chrono>
#include <cstdio>
#include <string>

namespace gp = gapf::planning;

int main(int argc, char** argv) {
  const std::string planner_name = argc > 1 ? argv[1] : "gapf";

  // A 40 m x 20 m x 20 m box with a tree canopy and a pole between start and goal.
  const gapf::Obstacle tree{.id = "T1", .shape = gapf::Shape::Sphere, .cls = gapf::ObstacleClass::Tree,
                          .p_W = {20.0, 10.0, 6.0}, .radius = 4.0};
  const gapf::Obstacle pole{.id = "P1", .shape = gapf::Shape::Column, .cls = gapf::ObstacleClass::Pole,
                          .p_W = {28.0, 7.0, 0.0}, .radius = 0.3, .height = 12.0};
  const gapf::Aabb bounds{{0.0, 0.0, 0.0}, {40.0, 20.0, 20.0}};
  const gapf::world::PrimitiveWorld world(bounds, {tree, pole});

  // One World as both interfaces: planners query it directly (PlanningProblem::world).
  const gp::PlanningProblem problem(&world, &world, /*start=*/{2.0, 10.0, 6.0}, /*goal=*/{38.0, 10.0, 6.0},
                                    /*radius=*/0.5, /*random_seed=*/1);

  const auto planner = gp::makePlanner(planner_name);
  const gp::PlanResult result = planner->solve(problem, gp::StopCondition::after(std::chrono::seconds(10)));

  // The goal in WGS84 for a home point (gapf::mapping), and the bundled model's class map (gapf::detect).
  const gapf::mapping::GeoFrame frame(47.3977, 8.5456);
  const gapf::mapping::Geodetic goal = frame.toGeodetic(problem.goal_W);
  const auto cls = gapf::detect::ClassMap::byName().map("Tree");

  std::printf("planner %s: status %s, %zu waypoints, length %.2f m, min clearance %.2f m\n", planner->name().c_str(),
              std::string(gp::toString(result.status)).c_str(), result.path.size(), result.length,
              result.min_clearance);
  std::printf("goal at lat %.6f lon %.6f; class \"Tree\" -> %s\n", goal.lat_deg, goal.lon_deg,
              cls ? std::string(gapf::toString(*cls)).c_str() : "discarded");
  return gp::isSuccess(result.status) ? 0 : 1;
}
