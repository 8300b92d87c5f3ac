// Heights from parallax (fusion.cpp, FusionConfig::parallax): buildings seen straight down from a
// lawnmower survey at 100 m, where one view gives no height, come out of the fit over the views;
// the boxes are the projections of densely sampled true surfaces (synthetic.hpp, independent of
// mapping's projectedBox), clipped at the image border as a detector's are.
#include "gapf/mapping/obstacle_map.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace gapf;
using namespace gapf::mapping;

namespace {

// A 4 x 8 lawnmower at 100 m (lines 45 m apart along north, photos every 25 m), nadir, 800 x 600.
std::vector<Transform> survey() {
  std::vector<Transform> poses;
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k < 8; ++k) poses.push_back(cameraPose(Vec3(-67.5 + 45.0 * l, -87.5 + 25.0 * k, 100.0), l % 2 ? 180.0 : 0.0, -90.0, 0.0));
  return poses;
}

const CameraIntrinsics kCamera = CameraIntrinsics::fromHorizontalFov(800, 600, 66.0);

// `shadow` (metres on the ground per metre of height, zero: none): the detector's box of every
// `shadow_every`-th view also takes in the building's cast shadow on the ground, as the bundled
// detector's boxes of the rendered survey do for some buildings (mapping/README.md "Heights from
// parallax").
std::vector<FusedObstacle> mapBuilding(const gapf::Obstacle& truth, const std::vector<Transform>& poses, double noise_px,
                                       const FusionConfig& fusion = {}, const Eigen::Vector2d& shadow = Eigen::Vector2d::Zero(),
                                       int shadow_every = 1) {
  ObstacleMapper mapper(kCamera, LiftConfig{}, fusion);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, noise_px);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    // The detector sees the part inside the image only.
    auto d = test::boxInImage(truth, kCamera, poses[i]);
    if (!d) continue;
    if (shadow.squaredNorm() > 0.0 && i % static_cast<std::size_t>(shadow_every) == 0) {
      // The shadow: the roof's outline moved along the sun's direction onto the ground.
      const double h = 2.0 * truth.half_extents.z();
      const Transform T_C_W = poses[i].inverse();
      for (int c = 0; c < 4; ++c) {
        const Vec3 p(truth.p_W.x() + ((c & 1) ? 1 : -1) * truth.half_extents.x() + h * shadow.x(),
                     truth.p_W.y() + ((c & 2) ? 1 : -1) * truth.half_extents.y() + h * shadow.y(), 0.0);
        const auto px = kCamera.project(T_C_W * p);
        if (!px) continue;
        d->x1 = std::min(d->x1, px->x()), d->x2 = std::max(d->x2, px->x());
        d->y1 = std::min(d->y1, px->y()), d->y2 = std::max(d->y2, px->y());
      }
      if (d->x2 <= 0 || d->y2 <= 0 || d->x1 >= kCamera.width || d->y1 >= kCamera.height) continue;
    }
    d->x1 = std::max(0.0, d->x1 + n(rng));
    d->y1 = std::max(0.0, d->y1 + n(rng));
    d->x2 = std::min(static_cast<double>(kCamera.width), d->x2 + n(rng));
    d->y2 = std::min(static_cast<double>(kCamera.height), d->y2 + n(rng));
    if (d->x2 - d->x1 < 4 || d->y2 - d->y1 < 4) continue;
    mapper.addFrame(static_cast<int>(i), poses[i], {*d});
  }
  return mapper.obstacles();
}

}  // namespace

TEST(Parallax, NadirSurveyGivesBuildingHeights) {
  for (const double h : {6.0, 15.0, 25.0, 40.0}) {
    SCOPED_TRACE(h);
    const gapf::Obstacle truth = test::building(Vec3(5, 10, 0.5 * h), Vec3(6, 8, 0.5 * h), 0.9);
    const auto fused = mapBuilding(truth, survey(), 0.0);
    ASSERT_EQ(fused.size(), 1u);
    const FusedObstacle& f = fused[0];
    EXPECT_EQ(f.height_source, "parallax");
    EXPECT_TRUE(f.height_measured);
    EXPECT_NEAR(2.0 * f.obstacle.half_extents.z(), h, 0.02 * h);
    EXPECT_NEAR(f.obstacle.p_W.x(), 5.0, 0.2);
    EXPECT_NEAR(f.obstacle.p_W.y(), 10.0, 0.2);
    EXPECT_NEAR(f.obstacle.half_extents.x(), 6.0, 0.2);
    EXPECT_NEAR(f.obstacle.half_extents.y(), 8.0, 0.2);
    // The height interval holds the truth and is narrow.
    EXPECT_LE(f.uncertainty.height_lower_m, h);
    EXPECT_GE(f.uncertainty.height_upper_m, h);
    EXPECT_LT(f.uncertainty.sigma_v_m, 0.05 * h);
  }
}

TEST(Parallax, NoisyBoxesStayWithinFifteenPercent) {
  for (const double h : {8.0, 20.0, 35.0}) {
    SCOPED_TRACE(h);
    const gapf::Obstacle truth = test::building(Vec3(-10, 0, 0.5 * h), Vec3(7, 5, 0.5 * h), 0.9);
    const auto fused = mapBuilding(truth, survey(), 2.0);
    ASSERT_EQ(fused.size(), 1u);
    EXPECT_EQ(fused[0].height_source, "parallax");
    const double mapped = 2.0 * fused[0].obstacle.half_extents.z();
    EXPECT_NEAR(mapped, h, 0.15 * h);
    // The interval is honest about the noise: it holds the truth.
    EXPECT_LE(fused[0].uncertainty.height_lower_m, h);
    EXPECT_GE(fused[0].uncertainty.height_upper_m, h);
  }
}

// Boxes that take in the building's cast shadow (sun 50 deg high in the south-east: 0.84 m of
// shadow per metre of height, to the north-west), in one view of three, move edges on the
// shadow's side outwards by up to tens of pixels. The robust loss leaves those edges out; least
// squares (a loss scale far above every residual) fits no box that passes the gates. (With the
// shadow in every view the fit takes it for a larger, low footprint: not handled.)
TEST(Parallax, BoxesWithTheCastShadowKeepTheHeightWithinFifteenPercent) {
  const Eigen::Vector2d shadow = Eigen::Vector2d(-1.0, 1.0).normalized() / std::tan(50.0 * M_PI / 180.0);
  const int every = 3;
  FusionConfig least_squares;
  least_squares.parallax.robust_scale_px = 1e6;
  int least_squares_within = 0;
  for (const double h : {8.0, 20.0, 35.0}) {
    SCOPED_TRACE(h);
    const gapf::Obstacle truth = test::building(Vec3(-10, 0, 0.5 * h), Vec3(7, 9, 0.5 * h), 0.9);
    const auto fused = mapBuilding(truth, survey(), 1.0, {}, shadow, every);
    ASSERT_EQ(fused.size(), 1u);
    EXPECT_EQ(fused[0].height_source, "parallax");
    EXPECT_NEAR(2.0 * fused[0].obstacle.half_extents.z(), h, 0.15 * h);
    EXPECT_LT((fused[0].obstacle.p_W.head<2>() - truth.p_W.head<2>()).norm(), 2.0);
    const auto ls = mapBuilding(truth, survey(), 1.0, least_squares, shadow, every);
    if (ls.size() == 1u && ls[0].height_source == "parallax" && std::abs(2.0 * ls[0].obstacle.half_extents.z() - h) <= 0.15 * h)
      ++least_squares_within;
    std::printf("figures: shadowed %.0f m building: robust %.1f m (%s), least squares %s %.1f m\n", h,
                2.0 * fused[0].obstacle.half_extents.z(), fused[0].height_source.c_str(),
                ls.empty() ? "-" : ls[0].height_source.c_str(), ls.empty() ? 0.0 : 2.0 * ls[0].obstacle.half_extents.z());
  }
  EXPECT_LT(least_squares_within, 3) << "the shadow should spoil a least-squares fit: the test would not see the robust loss";
}

TEST(Parallax, OnlyForNearNadirViewsAndWhenEnabled) {
  const gapf::Obstacle truth = test::building(Vec3(5, 10, 10), Vec3(6, 8, 10), 0.9);
  FusionConfig off;
  off.parallax.enabled = false;
  const auto without = mapBuilding(truth, survey(), 0.0, off);
  ASSERT_GE(without.size(), 1u);  // one view's foot is poor straight down: the views do not all associate
  for (const auto& f : without) EXPECT_NE(f.height_source, "parallax");
  // Oblique views (pitch -60) keep the single-view heights (parallax is for near-nadir views).
  std::vector<Transform> oblique;
  for (int k = 0; k < 8; ++k) oblique.push_back(cameraPose(Vec3(5, -60.0 + 4.0 * k, 40.0), 0.0, -60.0, 0.0));
  const auto fused = mapBuilding(truth, oblique, 0.0);
  ASSERT_GE(fused.size(), 1u);
  for (const auto& f : fused) EXPECT_NE(f.height_source, "parallax");
}

namespace {

// Lifted near-nadir views of one building as separate tracks would hold them: the observations
// of `moved` frames have their foot and ground box shifted by `shift` (as a tall building's poor
// nadir foot and ground box are), so that they do not associate with the others; `part` replaces
// those frames' boxes by their western `part` share (a facade or roof section the detector boxed).
std::vector<FusedObstacle> fuseSplit(const gapf::Obstacle& truth, const std::vector<std::size_t>& moved, const Eigen::Vector2d& shift,
                                     double part = 1.0, const FusionConfig& fusion = {}) {
  const Lifter lifter(kCamera, LiftConfig{});
  ObstacleFuser fuser(fusion);
  const auto poses = survey();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    // The detector sees the part inside the image only.
    auto d = test::boxInImage(truth, kCamera, poses[i]);
    if (!d) continue;
    const bool move = std::find(moved.begin(), moved.end(), i) != moved.end();
    if (move && part < 1.0) d->x2 = d->x1 + part * (d->x2 - d->x1);
    if (d->x2 - d->x1 < 4 || d->y2 - d->y1 < 4) continue;
    auto o = lifter.lift(*d, poses[i], static_cast<int>(i)).observation;
    if (!o) continue;
    if (move) {
      o->foot_W.head<2>() += shift;
      o->ground_box.translate(shift);
    }
    fuser.addFrame({*o});
  }
  return fuser.obstacles();
}

}  // namespace

// Two tracks of one building (its views' feet apart): their fitted footprints overlap, and the
// fit over both tracks' views passes the gates, so they are one building with the height of all
// views. Two buildings side by side keep their own.
TEST(Parallax, TracksOfOneBuildingBecomeOne) {
  const double h = 20.0;
  const gapf::Obstacle truth = test::building(Vec3(5, 10, 0.5 * h), Vec3(6, 8, 0.5 * h), 0.9);
  std::vector<std::size_t> later;
  for (std::size_t i = 16; i < 32; ++i) later.push_back(i);
  const auto fused = fuseSplit(truth, later, Eigen::Vector2d(40.0, 0.0));
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_EQ(fused[0].height_source, "parallax");
  EXPECT_NEAR(2.0 * fused[0].obstacle.half_extents.z(), h, 0.02 * h);
  EXPECT_NEAR(fused[0].obstacle.p_W.x(), 5.0, 0.2);
  EXPECT_NEAR(fused[0].obstacle.p_W.y(), 10.0, 0.2);
  EXPECT_GT(fused[0].observations, 8);
  // Without the rule (part_box_share 0) the two tracks stay two obstacles.
  FusionConfig off;
  off.part_box_share = 0.0;
  EXPECT_EQ(fuseSplit(truth, later, Eigen::Vector2d(40.0, 0.0), 1.0, off).size(), 2u);

  // Side by side, 3 m apart: two footprints that do not overlap, two buildings.
  const gapf::Obstacle west = test::building(Vec3(-6, 10, 7.5), Vec3(4.5, 8, 7.5), 0.9);
  const gapf::Obstacle east = test::building(Vec3(6, 10, 10.0), Vec3(4.5, 8, 10.0), 0.9);
  ObstacleMapper mapper(kCamera, LiftConfig{}, FusionConfig{});
  const auto poses = survey();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    std::vector<Detection2D> ds;
    for (const auto* b : {&west, &east}) {
      auto d = test::boxOf(*b, kCamera, poses[i]);
      if (d && d->x1 >= 0 && d->y1 >= 0 && d->x2 <= kCamera.width && d->y2 <= kCamera.height) ds.push_back(*d);
    }
    mapper.addFrame(static_cast<int>(i), poses[i], ds);
  }
  const auto two = mapper.obstacles();
  ASSERT_EQ(two.size(), 2u);
  for (const auto& f : two) EXPECT_EQ(f.height_source, "parallax");
}

// A track of boxes of a part of a building (its western 60 %) from frames whose whole box the
// detector missed: each lies inside the fitted building's projected box in its view, so it is
// left out; without the rule it stays as a second obstacle.
TEST(Parallax, PartBoxesInsideAFittedBuildingAreLeftOut) {
  const double h = 15.0;
  const gapf::Obstacle truth = test::building(Vec3(5, 10, 0.5 * h), Vec3(6, 8, 0.5 * h), 0.9);
  const auto fused = fuseSplit(truth, {20}, Eigen::Vector2d(30.0, 0.0), 0.6);
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_EQ(fused[0].height_source, "parallax");
  EXPECT_NEAR(2.0 * fused[0].obstacle.half_extents.z(), h, 0.02 * h);
  FusionConfig off;
  off.part_box_share = 0.0;
  EXPECT_EQ(fuseSplit(truth, {20}, Eigen::Vector2d(30.0, 0.0), 0.6, off).size(), 2u);
}
