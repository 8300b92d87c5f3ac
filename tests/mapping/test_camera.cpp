// Camera files, undistortion, and the ENU / camera conventions of gapf/common/camera.hpp as
// mapping uses them.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "synthetic.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>

using namespace gapf;
using namespace gapf::mapping;

std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

TEST(CameraFile, ParsesFocalLengthsAndDistortion) {
  const auto k = parseCameraJson(
      R"({"width": 1920, "height": 1080, "fx": 1400.5, "fy": 1401, "cx": 955, "cy": 541,
          "distortion": [-0.1, 0.02, 0.001, 0.002, -0.003]})", "cam.json");
  EXPECT_EQ(k.width, 1920);
  EXPECT_EQ(k.height, 1080);
  EXPECT_DOUBLE_EQ(k.fx, 1400.5);
  EXPECT_DOUBLE_EQ(k.cy, 541);
  EXPECT_DOUBLE_EQ(k.distortion[4], -0.003);
  EXPECT_TRUE(hasDistortion(k));
}

TEST(CameraFile, AcceptsHorizontalFieldOfView) {
  const auto k = parseCameraJson(R"({"width": 1280, "height": 720, "hfov_deg": 90})", "cam.json");
  EXPECT_NEAR(k.fx, 640.0, 1e-9);
  EXPECT_NEAR(k.fy, 640.0, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 640);
  EXPECT_DOUBLE_EQ(k.cy, 360);
  EXPECT_FALSE(hasDistortion(k));
}

TEST(CameraFile, ErrorsNameTheFileAndField) {
  auto e = errorOf([] { parseCameraJson(R"({"width": 1280, "fx": 1, "fy": 1})", "cam.json"); });
  EXPECT_NE(e.find("cam.json"), std::string::npos) << e;
  EXPECT_NE(e.find("height"), std::string::npos) << e;
  e = errorOf([] { parseCameraJson(R"({"width": 1280, "height": 720, "fx": -5, "fy": 1})", "cam.json"); });
  EXPECT_NE(e.find("fx"), std::string::npos) << e;
  e = errorOf([] { parseCameraJson(R"({"width": 1280, "height": 720, "fx": "wide", "fy": 1})", "cam.json"); });
  EXPECT_NE(e.find("\"fx\" must be a number"), std::string::npos) << e;
  e = errorOf([] { parseCameraJson(R"({"width": 1280, "height": 720, "hfov_deg": 80, "distortion": [1, 2]})", "cam.json"); });
  EXPECT_NE(e.find("distortion"), std::string::npos) << e;
  e = errorOf([] { parseCameraJson(R"({"width": 1280, "height": 720})", "cam.json"); });
  EXPECT_NE(e.find("hfov_deg"), std::string::npos) << e;
  e = errorOf([] { parseCameraJson("{not json", "cam.json"); });
  EXPECT_NE(e.find("cam.json: invalid JSON"), std::string::npos) << e;
  e = errorOf([] { loadCameraFile("/nonexistent/cam.json"); });
  EXPECT_NE(e.find("/nonexistent/cam.json"), std::string::npos) << e;
}

TEST(Undistorter, InvertsBrownConradyDistortion) {
  CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 80);
  k.distortion = {-0.15, 0.04, 0.0012, -0.0008, -0.005};
  const Undistorter u(k);
  double worst = 0.0, moved = 0.0;
  for (double x = 20; x < 1280; x += 150)
    for (double y = 20; y < 720; y += 100) {
      const Eigen::Vector2d ideal(x, y);
      const Eigen::Vector2d raw = test::distortPixel(k, ideal);
      worst = std::max(worst, (u.undistort(raw) - ideal).norm());
      moved = std::max(moved, (raw - ideal).norm());
    }
  EXPECT_GT(moved, 5.0);   // the distortion is not negligible...
  EXPECT_LT(worst, 0.05);  // ...and is undone to a twentieth of a pixel
  CameraIntrinsics plain = k;
  plain.distortion = {0, 0, 0, 0, 0};
  EXPECT_EQ(Undistorter(plain).undistort(Eigen::Vector2d(3.5, 7.25)), Eigen::Vector2d(3.5, 7.25));
}

TEST(Conventions, PointStraightBelowANadirCameraProjectsToThePrincipalPoint) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 80);
  for (double heading : {0.0, 37.0, 90.0, 250.0}) {
    const Transform T_W_C = cameraPose(Vec3(5, -3, 40), heading, -90, 0);
    auto px = k.project(T_W_C.inverse() * Vec3(5, -3, 0));
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->x(), k.cx, 1e-6);
    EXPECT_NEAR(px->y(), k.cy, 1e-6);
  }
}

TEST(Conventions, HeadingIsClockwiseFromNorthAndImageUpIsForward) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 80);
  // Heading 90 (east), pitch -45: a ground point east of the camera is at the image centre column,
  // one to its south is on the right, and a point further east is higher in the image.
  const Transform T = cameraPose(Vec3(0, 0, 20), 90, -45, 0);
  const Transform T_C_W = T.inverse();
  auto centre = k.project(T_C_W * Vec3(20, 0, 0));
  auto south = k.project(T_C_W * Vec3(20, -3, 0));
  auto further = k.project(T_C_W * Vec3(30, 0, 0));
  ASSERT_TRUE(centre && south && further);
  EXPECT_NEAR(centre->x(), k.cx, 1e-6);
  EXPECT_NEAR(centre->y(), k.cy, 1e-6);
  EXPECT_GT(south->x(), k.cx + 10);
  EXPECT_LT(further->y(), k.cy - 10);
  // cameraPoseOf uses the same convention for a resolved FramePose.
  FramePose p;
  p.p_W = Vec3(0, 0, 20);
  p.heading_deg = 90;
  p.pitch_deg = -45;
  EXPECT_TRUE(cameraPoseOf(p).isApprox(T));
  FramePose unresolved;
  EXPECT_THROW(cameraPoseOf(unresolved), std::logic_error);
}
