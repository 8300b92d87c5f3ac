#include "gapf/common/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gapf {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double hfov_deg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_deg * kDegToRad);
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

void CameraIntrinsics::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("camera: ") + name + " must be a positive number");
  };
  if (width <= 0) throw std::invalid_argument("camera: width must be a positive integer");
  if (height <= 0) throw std::invalid_argument("camera: height must be a positive integer");
  positive(fx, "fx");
  positive(fy, "fy");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw std::invalid_argument("camera: cx, cy must be finite");
}

std::optional<Eigen::Vector2d> CameraIntrinsics::project(const Vec3& p_C) const {
  if (p_C.z() <= 1e-9) return std::nullopt;
  return Eigen::Vector2d(fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy);
}

Vec3 CameraIntrinsics::ray(const Eigen::Vector2d& pixel) const {
  return Vec3((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0).normalized();
}

Eigen::Matrix3d cameraRotation(double heading_deg, double pitch_deg, double roll_deg) {
  Eigen::Matrix3d R_level;  // columns: x_C = east, y_C = down, z_C = north
  R_level << 1, 0, 0,
             0, 0, 1,
             0, -1, 0;
  const Eigen::Matrix3d Rz_heading = Eigen::AngleAxisd(-heading_deg * kDegToRad, Vec3::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d Rx_pitch = Eigen::AngleAxisd(pitch_deg * kDegToRad, Vec3::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d Rz_roll = Eigen::AngleAxisd(roll_deg * kDegToRad, Vec3::UnitZ()).toRotationMatrix();
  return Rz_heading * Rx_pitch * R_level * Rz_roll;
}

Transform cameraPose(const Vec3& p_W, double heading_deg, double pitch_deg, double roll_deg) {
  Transform T_W_C = Transform::Identity();
  T_W_C.linear() = cameraRotation(heading_deg, pitch_deg, roll_deg);
  T_W_C.translation() = p_W;
  return T_W_C;
}

}  // namespace gapf
