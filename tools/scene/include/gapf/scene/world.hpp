#pragma once
// A synthetic world for the scene renderer: the ground truth from which gapf-render makes aerial
// frames (training data, detector/mapping test input, the bundled sample sequence).
// Frame W = local ENU (frames.hpp); the ground is the plane z = 0, or a sloped plane through the
// origin (ground_slope); every object stands on it.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/common/obstacle.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace gapf::scene {

// Deciduous tree: a vertical trunk cylinder and a canopy made of a few overlapping lobes, all
// inside the canopy's bounding sphere of radius canopy_radius centred trunk_height +
// canopy_radius above the base (so trunk_height is the clear height under the canopy). The
// trunk is drawn up to the canopy centre (its upper part is hidden by the canopy).
struct Tree {
  std::string id;
  Vec3 base_W = Vec3::Zero();  // trunk base on the ground
  double trunk_radius = 0.15;
  double trunk_height = 2.0;
  double canopy_radius = 2.5;
  std::uint64_t look = 0;  // appearance seed: colours, canopy lobes
  Vec3 canopyCentre() const { return base_W + Vec3(0, 0, trunk_height + canopy_radius); }
};

// Utility/lamp pole: a vertical cylinder (a lamp pole may carry a short arm; `look` decides).
struct Pole {
  std::string id;
  Vec3 base_W = Vec3::Zero();
  double radius = 0.2;
  double height = 8.0;
  std::uint64_t look = 0;
};

// Road sign: a thin post and a plate at its top. `height` is the top of the plate; the plate is
// centred on the post axis and faces heading_deg (clockwise from north, like camera heading).
struct Sign {
  std::string id;
  Vec3 base_W = Vec3::Zero();
  double pole_radius = 0.05;
  double height = 3.2;
  double plate_w = 1.2;
  double plate_h = 0.9;
  double heading_deg = 0.0;
  std::uint64_t look = 0;
  static constexpr double kPlateThickness = 0.06;
};

enum class RoofStyle { Flat, Gable };

// Axis-aligned building (so a planning Box fits it exactly). `height` is the total height (roof
// top or ridge); a gable roof rises roof_height above the eaves, ridge along the longer side.
struct Building {
  std::string id;
  Vec3 centre_W = Vec3::Zero();  // centre of the footprint on the ground
  double size_x = 10.0, size_y = 8.0, height = 6.0;
  RoofStyle roof = RoofStyle::Flat;
  double roof_height = 0.0;  // gable only; 0 <= roof_height < height
  std::uint64_t look = 0;
};

// Distractor (not an obstacle class): a car, body plus cabin.
struct Car {
  std::string id;
  Vec3 centre_W = Vec3::Zero();  // centre of the footprint on the ground
  double length = 4.4, width = 1.8, height = 1.5;
  double heading_deg = 0.0;  // direction of the car's length, clockwise from north
  std::uint64_t look = 0;
};

// A road painted on the ground: a polyline (x, y in W) of the given width.
struct Road {
  std::vector<Eigen::Vector2d> points_W;
  double width = 6.0;
  bool centre_line = true;
};

struct SceneWorld {
  gapf::Aabb area;  // where objects were placed; the ground extends beyond it
  std::vector<Tree> trees;
  std::vector<Pole> poles;
  std::vector<Sign> signs;
  std::vector<Building> buildings;
  std::vector<Car> cars;
  std::vector<Road> roads;
  std::uint64_t ground_look = 0;  // ground texture palette and noise seed
  std::uint64_t seed = 0;         // the seed generateWorld was called with (informational)
  // The ground z = ground_slope . (x, y): dz/dx, dz/dy (0, 0: the flat ground z = 0).
  Eigen::Vector2d ground_slope = Eigen::Vector2d::Zero();
  double groundHeight(double x, double y) const { return ground_slope.x() * x + ground_slope.y() * y; }
};

struct WorldGenConfig {
  double size_x = 140.0, size_y = 140.0;  // area, centred on the origin
  int min_roads = 0, max_roads = 2;
  int min_buildings = 2, max_buildings = 8;
  int min_trees = 8, max_trees = 30;
  int min_poles = 4, max_poles = 12;
  int min_signs = 4, max_signs = 12;
  int min_cars = 0, max_cars = 10;
  double tree_canopy_radius_min = 1.5, tree_canopy_radius_max = 4.0;
  double pole_radius_min = 0.15, pole_radius_max = 0.4;
  double pole_height_min = 6.0, pole_height_max = 15.0;
  double building_size_min = 5.0, building_size_max = 20.0;
  double building_height_min = 3.0, building_height_max = 18.0;

  // Town layout, for training data that looks like real drone photos (off by default, so the
  // default worlds are unchanged): axis-aligned streets, buildings of real kinds and proportions
  // (garages, houses, villas, blocks, halls and arenas) in rows along the streets, street-tree
  // rows, clumps with touching crowns, parked cars, buses and people as distractors.
  bool town = false;
  int min_buses = 0, max_buses = 0;    // distractors: Car objects 9-18 m long
  int min_people = 0, max_people = 0;  // distractors: Car objects under 1 m long (a person)
};

// The town preset (town = true, a 260 m area, more of everything): see tools/scene/README.md.
WorldGenConfig townWorldGenConfig();

// A random world with objects of every class (counts and sizes drawn from cfg), no two objects
// overlapping, none on a road except cars. Same (cfg, seed) -> same world.
SceneWorld generateWorld(const WorldGenConfig& cfg, std::uint64_t seed);

// Ground truth for planning/mapping, one obstacle per object, confidence 1, same id:
//   tree     -> Sphere at canopyCentre(), radius canopy_radius (the bounding sphere of all lobes;
//               the trunk is left out: it lies under the canopy, inside the tree's Eq. 7 threat
//               zone for every trunk_height used here, and detection sees one tree object)
//   pole     -> Column (base, radius, height)
//   sign     -> Column (base, radius of the circle around the plate, height)
//   building -> Box (axis aligned; centre at half height, half extents of the footprint/height)
// Cars are distractors and not returned.
std::vector<gapf::Obstacle> toObstacles(const SceneWorld& world);

// Throws std::invalid_argument naming the object and field (e.g. "trees[3].canopy_radius").
void validate(const SceneWorld& world);

// Stable 64-bit mixing (splitmix64), used to derive seeds: frame i of a dataset with seed S uses
// deriveSeed(S, i).
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace gapf::scene
