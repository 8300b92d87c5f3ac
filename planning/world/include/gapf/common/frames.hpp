#pragma once
// Frame and naming convention used throughout gapf (documented once, here).
//
//   W  world: local ENU (x east, y north, z up), metres. Origin = the home point (first frame or
//      a given home). Planning happens in W.
//   B  body of the UAV (FLU: x forward, y left, z up).
//   C  camera: OpenCV convention (x right, y down, z along the optical axis).
//   G  geodetic WGS84 (lat, lon in degrees; alt in metres above the ellipsoid or relative to home,
//      as each field says).
//
//   p_W        a point expressed in W.
//   T_W_C      the pose of C in W: p_W = T_W_C * p_C.
//   R_W_C      the rotation part of T_W_C.
#include <Eigen/Geometry>

namespace gapf {

using Vec3 = Eigen::Vector3d;
using Transform = Eigen::Isometry3d;

}  // namespace gapf
