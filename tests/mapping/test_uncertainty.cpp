// Obstacle uncertainty (mapping/README.md, "Uncertainty"): the position covariance from the
// pose-noise model and the spread of the views, the height interval, and the inflation the
// planner uses.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/json_adapter.hpp"
#include "gapf/mapping/uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace gapf;
using namespace gapf::mapping;

namespace {

LiftedObservation view(ObstacleClass cls, const Vec3& foot, const Vec3& camera, int frame, double h = 8.0, bool measured = true) {
  LiftedObservation o;
  o.cls = cls;
  o.confidence = 0.8;
  o.foot_W = foot;
  o.camera_W = camera;
  o.radius = 0.3;
  o.height = h;
  o.height_measured = measured;
  o.range_m = (foot - camera).head<2>().norm();
  o.frame_index = frame;
  return o;
}

FusionConfig noiseOnly(double gps, double heading_deg, double alt = 0.0) {
  FusionConfig c;
  c.uncertainty.pose = {gps, heading_deg, alt};
  c.uncertainty.lift_sigma_m = 0.0;
  c.uncertainty.lift_sigma_per_m = 0.0;
  return c;
}

}  // namespace

TEST(Uncertainty, OneViewGpsAndHeadingGiveTheExpectedEllipse) {
  // Camera 40 m south of a pole, looking north: a heading error moves the foot east-west by
  // range x dpsi, the GPS error moves it in every direction.
  ObstacleFuser fuser(noiseOnly(1.5, 3.0));
  fuser.addFrame({view(ObstacleClass::Pole, Vec3(0, 40, 0), Vec3(0, 0, 30), 0)});
  const auto u = fuser.obstacles().at(0).uncertainty;
  const double s_heading = 40.0 * 3.0 * M_PI / 180.0;
  EXPECT_NEAR(u.position_cov_m2(0, 0), 1.5 * 1.5 + s_heading * s_heading, 1e-9);  // east: across the view
  EXPECT_NEAR(u.position_cov_m2(1, 1), 1.5 * 1.5, 1e-9);                          // north: along it
  EXPECT_NEAR(u.position_cov_m2(0, 1), 0.0, 1e-9);
  EXPECT_NEAR(u.sigma_h_m, std::hypot(1.5, s_heading), 1e-9);
}

TEST(Uncertainty, AltitudeErrorScalesAlongTheViewAndTheHeight) {
  ObstacleFuser fuser(noiseOnly(0.0, 0.0, 0.6));
  fuser.addFrame({view(ObstacleClass::Pole, Vec3(0, 40, 0), Vec3(0, 0, 30), 0, 9.0)});
  const auto u = fuser.obstacles().at(0).uncertainty;
  EXPECT_NEAR(u.position_cov_m2(1, 1), std::pow(40.0 * 0.6 / 30.0, 2), 1e-9);
  EXPECT_NEAR(u.position_cov_m2(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(u.sigma_v_m, 9.0 * 0.6 / 30.0, 1e-9);
}

TEST(Uncertainty, PoseNoiseIsNotAveragedAwayButTheScatterIs) {
  // Ten identical views: the pose share stays (GPS errors drift slowly, they do not average out);
  // scattered views add their standard error, which shrinks with more views.
  ObstacleFuser same(noiseOnly(2.0, 0.0));
  for (int i = 0; i < 10; ++i) same.addFrame({view(ObstacleClass::Pole, Vec3(0, 40, 0), Vec3(0, i, 30), i)});
  EXPECT_NEAR(same.obstacles().at(0).uncertainty.sigma_h_m, 2.0, 1e-9);

  auto scattered = [](int n) {
    ObstacleFuser f(noiseOnly(0.0, 0.0));
    for (int i = 0; i < n; ++i) f.addFrame({view(ObstacleClass::Pole, Vec3(i % 2 ? 0.4 : -0.4, 40, 0), Vec3(0, 0, 30), i)});
    return f.obstacles().at(0).uncertainty;
  };
  EXPECT_NEAR(scattered(4).position_cov_m2(0, 0), 0.16 / 4, 1e-9);
  EXPECT_NEAR(scattered(16).position_cov_m2(0, 0), 0.16 / 16, 1e-9);
}

TEST(Uncertainty, TheLiftingFloorCoversASingleView) {
  FusionConfig c;  // defaults
  c.uncertainty.pose = {0.0, 0.0, 0.0};
  ObstacleFuser fuser(c);
  fuser.addFrame({view(ObstacleClass::Sign, Vec3(0, 50, 0), Vec3(0, 0, 30), 0, 3.0)});
  const double s = c.uncertainty.lift_sigma_m + c.uncertainty.lift_sigma_per_m * 50.0;
  EXPECT_NEAR(fuser.obstacles().at(0).uncertainty.sigma_h_m, s, 1e-9);
}

TEST(Uncertainty, TheEllipseCoversSimulatedPoseErrors) {
  // Monte Carlo through the geometry itself: shift the camera by a GPS error and turn the view by
  // a heading error; the foot moves accordingly. k = 2 sigma_h must hold at least 86 % of them.
  const Vec3 cam(3, -5, 35), foot(20, 30, 0);
  ObstacleFuser fuser(noiseOnly(2.0, 3.0));
  fuser.addFrame({view(ObstacleClass::Pole, foot, cam, 0)});
  const double sigma = fuser.obstacles().at(0).uncertainty.sigma_h_m;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  int inside = 0;
  const int trials = 20000;
  for (int i = 0; i < trials; ++i) {
    const double dpsi = 3.0 * M_PI / 180.0 * n(rng);
    const Eigen::Vector2d d = (foot - cam).head<2>();
    // Heading is clockwise from north: the view turns by -dpsi in the ENU plane.
    const Eigen::Vector2d turned = Eigen::Rotation2Dd(-dpsi) * d;
    const Eigen::Vector2d err = turned - d + Eigen::Vector2d(2.0 * n(rng), 2.0 * n(rng));
    inside += err.norm() <= 2.0 * sigma ? 1 : 0;
  }
  EXPECT_GE(double(inside) / trials, 0.86);
}

TEST(Uncertainty, HeightIntervalOfATreeReachesAboveItsTopAndDefaultsSpanTheClass) {
  FusionConfig c;
  ObstacleFuser fuser(c);
  fuser.addFrame({view(ObstacleClass::Tree, Vec3(0, 40, 0), Vec3(0, 0, 30), 0, 7.0),
                  view(ObstacleClass::Pole, Vec3(15, 40, 0), Vec3(0, 0, 30), 0, 8.0, /*measured=*/false)});
  fuser.addFrame({view(ObstacleClass::Tree, Vec3(0, 40, 0), Vec3(0, 2, 30), 1, 8.0)});
  const auto fused = fuser.obstacles();
  const auto& tree = fused.at(0).uncertainty;
  EXPECT_GT(tree.sigma_v_m, 0.0);
  EXPECT_NEAR(tree.height_upper_m, 7.5 + c.uncertainty.top_above_m[0] + 2.0 * tree.sigma_v_m, 1e-9);
  EXPECT_NEAR(tree.height_lower_m, 7.5 - c.uncertainty.top_below_m[0] - 2.0 * tree.sigma_v_m, 1e-9);
  const auto& pole = fused.at(1).uncertainty;  // a class default height: the class's span
  EXPECT_EQ(pole.height_lower_m, c.uncertainty.default_height_lower_m[1]);
  EXPECT_EQ(pole.height_upper_m, c.uncertainty.default_height_upper_m[1]);
}

TEST(Uncertainty, InflatedShapesGrowSidewaysAndReachTheUpperBound) {
  gapf::Obstacle col;
  col.shape = gapf::Shape::Column;
  col.p_W = Vec3(1, 2, 0);
  col.radius = 0.3;
  col.height = 8;
  const auto c = inflatedObstacle(col, 2.0, 1.5);
  EXPECT_DOUBLE_EQ(c.radius, 2.3);
  EXPECT_DOUBLE_EQ(c.height, 9.5);
  EXPECT_EQ(c.p_W, col.p_W);

  gapf::Obstacle box;
  box.shape = gapf::Shape::Box;
  box.p_W = Vec3(0, 0, 5);
  box.half_extents = Vec3(4, 3, 5);
  const auto b = inflatedObstacle(box, 1.0, 2.0);
  EXPECT_DOUBLE_EQ(b.bounds().min.z(), 0.0);  // still on the ground
  EXPECT_DOUBLE_EQ(b.bounds().max.z(), 12.0);
  EXPECT_DOUBLE_EQ(b.half_extents.x(), 5.0);

  gapf::Obstacle tree;
  tree.shape = gapf::Shape::Sphere;
  tree.p_W = Vec3(0, 0, 5);
  tree.radius = 2;
  const auto low = inflatedObstacle(tree, 1.0, 3.0);  // top must rise 3 m, sideways 1 m
  EXPECT_DOUBLE_EQ(low.radius, 3.0);
  EXPECT_DOUBLE_EQ(low.bounds().max.z(), 10.0);
  const auto wide = inflatedObstacle(tree, 3.0, 1.0);  // the radius alone raises the top enough
  EXPECT_DOUBLE_EQ(wide.bounds().max.z(), 10.0);
  EXPECT_DOUBLE_EQ(wide.p_W.z(), 5.0);
}

TEST(Uncertainty, InflationIsReducedOnlyWhereAStartOrGoalNeedsIt) {
  FusionConfig c = noiseOnly(2.0, 0.0);
  ObstacleFuser fuser(c);
  fuser.addFrame({view(ObstacleClass::Pole, Vec3(0, 40, 0), Vec3(0, 0, 30), 0),
                  view(ObstacleClass::Pole, Vec3(30, 40, 0), Vec3(0, 0, 30), 0)});
  const auto fused = fuser.obstacles();
  const Vec3 start(2.5, 40, 3);  // 2.2 m from the first pole's surface; k = 2 would want 4 m
  const auto map = inflateForPlanning(fused, InflationConfig{}, {start}, 0.3);
  ASSERT_EQ(map.inflation.size(), 2u);
  EXPECT_TRUE(map.inflation[0].reduced);
  EXPECT_LT(map.inflation[0].k, 2.0);
  EXPECT_GE(gapf::surfaceDistance(map.obstacles[0], start).distance, 0.3 - 1e-6);
  EXPECT_NEAR(gapf::surfaceDistance(map.obstacles[0], start).distance, 0.3, 1e-3);  // as much as fits
  EXPECT_FALSE(map.inflation[1].reduced);
  EXPECT_DOUBLE_EQ(map.inflation[1].horizontal_m, 4.0);
  EXPECT_DOUBLE_EQ(map.obstacles[1].radius, 4.3);

  const auto j = fusedObstaclesJson(fused, std::nullopt, &map.inflation);
  EXPECT_DOUBLE_EQ(j[1]["uncertainty"]["sigma_h_m"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j[1]["inflation"]["horizontal_m"].get<double>(), 4.0);
  EXPECT_EQ(j[0]["inflation"]["reduced"], true);
  EXPECT_EQ(j[1]["uncertainty"]["height_bounds_m"].size(), 2u);
  EXPECT_THROW(inflateForPlanning(fused, InflationConfig{-1.0}, {}, 0.3), gapf::InputError);
}

TEST(Uncertainty, TheMappingConfigCarriesThePoseNoiseModel) {
  const auto c = parseMappingConfig(R"({"fusion": {"gps_sigma_m": 0.05, "heading_sigma_deg": 1.0, "altitude_sigma_m": 0.1,
                                                   "lift_sigma_m": 0.3, "lift_sigma_per_m": 0.02, "interval_sigmas": 3}})",
                                    "mapping.json");
  EXPECT_EQ(c.fusion.uncertainty.pose.gps_sigma_m, 0.05);
  EXPECT_EQ(c.fusion.uncertainty.pose.heading_sigma_deg, 1.0);
  EXPECT_EQ(c.fusion.uncertainty.pose.altitude_sigma_m, 0.1);
  EXPECT_EQ(c.fusion.uncertainty.lift_sigma_per_m, 0.02);
  EXPECT_EQ(c.fusion.uncertainty.interval_sigmas, 3.0);
  try {
    parseMappingConfig(R"({"fusion": {"gps_sigma_m": -1}})", "mapping.json");
    FAIL() << "a negative sigma was accepted";
  } catch (const gapf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fusion.gps_sigma_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ObstacleFuser(noiseOnly(-1.0, 0.0)), gapf::InputError);
}
