#pragma once
// Pinhole camera and the camera-pose convention shared by mapping (lifting detections), the scene
// renderer (making frames) and the pipeline. Frames: see frames.hpp.
//
// Pose from telemetry angles (degrees, DJI gimbal convention):
//   heading  clockwise from north (0 = north, 90 = east)
//   pitch    0 = horizontal, -90 = straight down (nadir), positive = up
//   roll     about the optical axis, positive = image rotates clockwise
// R_W_C = Rz(-heading) * Rx(pitch) * R_level * Rz(roll), where R_level is the camera looking north,
// level: x_C = east, y_C = down, z_C = north.
#include "gapf/common/frames.hpp"

#include <array>
#include <optional>

namespace gapf {

struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  // OpenCV order k1, k2, p1, p2, k3; zero = no distortion. Pixels handed to ray() are undistorted
  // (mapping undistorts with OpenCV before lifting).
  std::array<double, 5> distortion{0, 0, 0, 0, 0};

  // From a horizontal field of view, principal point at the image centre, square pixels.
  static CameraIntrinsics fromHorizontalFov(int width, int height, double hfov_deg);

  // Throws std::invalid_argument naming the field for non-positive sizes/focal lengths.
  void validate() const;

  // Projects p_C (z > 0) to undistorted pixel coordinates; std::nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Vec3& p_C) const;
  // Unit ray in C through an undistorted pixel.
  Vec3 ray(const Eigen::Vector2d& pixel) const;
};

Eigen::Matrix3d cameraRotation(double heading_deg, double pitch_deg, double roll_deg);
Transform cameraPose(const Vec3& p_W, double heading_deg, double pitch_deg, double roll_deg);

}  // namespace gapf
