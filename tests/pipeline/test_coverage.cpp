// Ground coverage (pipeline/coverage.hpp): footprints against closed-form geometry, and the
// verdict's thresholds.
#include "analytic_terrain.hpp"
#include "gapf/common/camera.hpp"
#include "gapf/pipeline/coverage.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

using namespace gapf;
using namespace gapf::pipeline;

namespace {

// A nadir camera (pitch -90) at height h with a 90 degree horizontal field of view on a square
// image sees a 2h x 2h square of ground centred under it.
GroundCoverage nadirAt(double e, double n, double h) {
  GroundCoverage g(0.0, 150.0);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(800, 800, 90.0);
  g.addFrame(k, cameraPose(Vec3(e, n, h), 0.0, -90.0, 0.0));
  return g;
}

}  // namespace

TEST(Coverage, NadirFootprintIsTheClosedFormSquare) {
  const GroundCoverage g = nadirAt(0, 0, 20);
  ASSERT_EQ(g.footprints().size(), 1u);
  for (const auto& p : g.footprints()[0]) EXPECT_NEAR(std::max(std::abs(p.x()), std::abs(p.y())), 20.0, 1e-6);
  const PathCoverage c = g.assess({Vec3(-10, 0, 5), Vec3(10, 0, 5)}, Vec3(-10, 0, 5), Vec3(10, 0, 5));
  EXPECT_NEAR(c.observed_area_m2, 40.0 * 40.0, 40.0 * 4 * 0.25);  // within one cell along the border
  EXPECT_TRUE(c.start_observed && c.goal_observed);
  EXPECT_DOUBLE_EQ(c.unobserved_m, 0.0);
  EXPECT_DOUBLE_EQ(c.length_m, 20.0);
}

TEST(Coverage, OverADemTheFootprintMeetsItsGround) {
  GroundCoverage g(0.0, 150.0);
  g.setTerrain(gapf::testing::raisedGround(8.0));  // a DEM's kind of terrain, 8 m up everywhere
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(800, 800, 90.0);
  g.addFrame(k, cameraPose(Vec3(0, 0, 20), 0.0, -90.0, 0.0));
  ASSERT_EQ(g.footprints().size(), 1u);
  // 12 m above that ground: a 24 x 24 m square, not flat ground's 40 x 40.
  for (const auto& p : g.footprints()[0]) EXPECT_NEAR(std::max(std::abs(p.x()), std::abs(p.y())), 12.0, 0.01);
  // A camera below the ground sees none.
  g.addFrame(k, cameraPose(Vec3(50, 0, 5), 0.0, -90.0, 0.0));
  EXPECT_EQ(g.footprints().size(), 1u);
}

TEST(Coverage, ThePathBeyondTheFootprintIsMeasured) {
  const GroundCoverage g = nadirAt(0, 0, 20);
  // From the centre to 60 m east: 40 of the 60 m lie beyond the square's edge at x = 20.
  const PathCoverage c = g.assess({Vec3(0, 0, 5), Vec3(60, 0, 5)}, Vec3(0, 0, 5), Vec3(60, 0, 5));
  EXPECT_NEAR(c.unobserved_m, 40.0, 0.3);
  EXPECT_NEAR(c.fraction, 40.0 / 60.0, 0.01);
  EXPECT_TRUE(c.start_observed);
  EXPECT_FALSE(c.goal_observed);
  EXPECT_EQ(judgeCoverage(c, 1, 0, {}).status, "unobserved");
}

TEST(Coverage, AHorizonCameraIsCutAtTheRange) {
  GroundCoverage g(0.0, 50.0);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(800, 600, 60.0);
  g.addFrame(k, cameraPose(Vec3(0, 0, 10), 0.0, 0.0, 0.0));  // level, looking north
  ASSERT_EQ(g.footprints().size(), 1u);
  for (const auto& p : g.footprints()[0]) EXPECT_LE(p.norm(), 50.0 + 1e-6);
  // A camera below the ground or looking up sees none.
  GroundCoverage none(0.0, 50.0);
  none.addFrame(k, cameraPose(Vec3(0, 0, -1), 0.0, -90.0, 0.0));
  none.addFrame(k, cameraPose(Vec3(0, 0, 10), 0.0, 89.0, 0.0));
  EXPECT_TRUE(none.footprints().empty());
  const PathCoverage c = none.assess({Vec3(0, 0, 5), Vec3(1, 0, 5)}, Vec3(0, 0, 5), Vec3(1, 0, 5));
  EXPECT_FALSE(c.start_observed);
  EXPECT_DOUBLE_EQ(c.fraction, 1.0);
}

TEST(Coverage, VerdictThresholds) {
  PathCoverage c;
  c.start_observed = c.goal_observed = true;
  c.length_m = 100.0;
  c.unobserved_m = 5.0;
  c.fraction = 0.05;
  const CoverageConfig cfg;
  EXPECT_EQ(judgeCoverage(c, 10, 0, cfg).status, "");  // 5% is allowed
  c.unobserved_m = 5.1;
  c.fraction = 0.051;
  EXPECT_EQ(judgeCoverage(c, 10, 0, cfg).status, "unobserved");
  c.fraction = 0.0;
  EXPECT_EQ(judgeCoverage(c, 20, 20, cfg).status, "");  // half skipped is allowed
  EXPECT_EQ(judgeCoverage(c, 20, 21, cfg).status, "too_few_frames");
}
