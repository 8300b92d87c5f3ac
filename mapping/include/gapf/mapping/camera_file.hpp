#pragma once
// Camera intrinsics from a camera file, and undistortion of detector pixels (OpenCV).
//
// Camera file (JSON):
//   {"width": 1280, "height": 720, "fx": 900, "fy": 900, "cx": 640, "cy": 360,
//    "distortion": [k1, k2, p1, p2, k3]}                      (distortion optional, OpenCV order)
// or, instead of fx/fy, "hfov_deg": 80 (square pixels; cx, cy default to the image centre).
#include "gapf/common/camera.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gapf::mapping {

// Throws gapf::InputError naming the file and the field on any error.
CameraIntrinsics loadCameraFile(const std::filesystem::path& path);
// Same, from the file's text; `source` names it in messages.
CameraIntrinsics parseCameraJson(std::string_view text, std::string_view source);

bool hasDistortion(const CameraIntrinsics& k);
// Throws InputError (prefixed by `where`) for a camera no real lens has: a field of view outside
// [0.5, 179] deg on either axis (fx or fy in the wrong unit), or a distortion that is not
// one-to-one over the image (its Jacobian changes sign: undistortion would have no unique answer).
void checkCameraPlausible(const CameraIntrinsics& k, const std::string& where);

// Maps raw (distorted) image pixels to undistorted pixels of the same pinhole camera, which is
// what CameraIntrinsics::ray() expects. Identity when the camera has no distortion.
class Undistorter {
 public:
  explicit Undistorter(const CameraIntrinsics& k);
  ~Undistorter();
  Undistorter(Undistorter&&) noexcept;
  Undistorter& operator=(Undistorter&&) noexcept;

  Eigen::Vector2d undistort(const Eigen::Vector2d& pixel) const;
  std::vector<Eigen::Vector2d> undistort(const std::vector<Eigen::Vector2d>& pixels) const;
  const CameraIntrinsics& intrinsics() const { return k_; }

 private:
  struct Impl;
  CameraIntrinsics k_;
  std::unique_ptr<Impl> impl_;  // OpenCV matrices; null without distortion
};

}  // namespace gapf::mapping
