// Heights from parallax (fusion.cpp, FusionConfig::parallax): buildings seen straight down from a
// lawnmower survey at 100 m, where one view gives no height, come out of the fit over the views;
// the boxes are the projections of densely sampled true surfaces (synthetic.hpp, independent of
// mapping's projectedBox), clipped at the image border as a detector's are.
#include "gapf/mapping/obstacle_map.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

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

std::vector<FusedObstacle> mapBuilding(const gapf::Obstacle& truth, const std::vector<Transform>& poses, double noise_px,
                                       const FusionConfig& fusion = {}) {
  ObstacleMapper mapper(kCamera, LiftConfig{}, fusion);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, noise_px);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    auto d = test::boxOf(truth, kCamera, poses[i]);
    if (!d) continue;
    // The detector sees the part inside the image only.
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
