#pragma once
// Synthetic views for the mapping tests: the image box of a known 3D object, computed by
// projecting a dense sampling of its surface through gapf::CameraIntrinsics::project (independent
// of mapping's own projectedBox), optionally with Brown-Conrady distortion applied by hand.
#include "gapf/common/camera.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/common/obstacle.hpp"
#include "obstacle_shapes.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>
#include <vector>

namespace gapf::mapping::test {

inline Eigen::Vector2d distortPixel(const CameraIntrinsics& k, const Eigen::Vector2d& px) {
  const double x = (px.x() - k.cx) / k.fx, y = (px.y() - k.cy) / k.fy;
  const double k1 = k.distortion[0], k2 = k.distortion[1], p1 = k.distortion[2], p2 = k.distortion[3],
               k3 = k.distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

inline std::vector<Vec3> surfaceSamples(const gapf::Obstacle& o, bool with_trunk) {
  std::vector<Vec3> pts;
  switch (o.shape) {
    case gapf::Shape::Sphere:
      for (int i = 0; i <= 180; ++i)
        for (int j = 0; j < 360; ++j) {
          const double th = M_PI * i / 180.0, ph = 2 * M_PI * j / 360.0;
          pts.push_back(o.p_W + o.radius * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
        }
      if (with_trunk) pts.push_back(Vec3(o.p_W.x(), o.p_W.y(), 0.0));
      break;
    case gapf::Shape::Column:
      for (int j = 0; j < 1440; ++j) {
        const double ph = 2 * M_PI * j / 1440.0;
        const Vec3 rim = o.p_W + o.radius * Vec3(std::cos(ph), std::sin(ph), 0);
        pts.push_back(rim);
        pts.push_back(rim + Vec3(0, 0, o.height));
      }
      break;
    case gapf::Shape::Box:
      for (int i = 0; i < 8; ++i)
        pts.push_back(o.p_W + Vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1).cwiseProduct(o.half_extents));
      break;
  }
  return pts;
}

// The detection box of `o` seen from T_W_C; std::nullopt when any sample is behind the camera.
// With distortion in `k`, the box is that of the distorted projections (what a detector sees).
inline std::optional<Detection2D> boxOf(const gapf::Obstacle& o, const CameraIntrinsics& k,
                                        const Transform& T_W_C, bool with_trunk = true) {
  const Transform T_C_W = T_W_C.inverse();
  double x1 = 1e300, y1 = 1e300, x2 = -1e300, y2 = -1e300;
  bool distorted = false;
  for (double d : k.distortion) distorted = distorted || d != 0.0;
  for (const Vec3& p : surfaceSamples(o, with_trunk && o.shape == gapf::Shape::Sphere)) {
    auto px = k.project(T_C_W * p);
    if (!px) return std::nullopt;
    Eigen::Vector2d q = distorted ? distortPixel(k, *px) : *px;
    x1 = std::min(x1, q.x());
    x2 = std::max(x2, q.x());
    y1 = std::min(y1, q.y());
    y2 = std::max(y2, q.y());
  }
  Detection2D d;
  d.x1 = x1;
  d.y1 = y1;
  d.x2 = x2;
  d.y2 = y2;
  d.cls = o.cls;
  d.confidence = o.confidence;
  return d;
}

// The detection box of a Box obstacle `o` as a detector boxes it: the part of its projection
// inside the image (a building at the border leans out of the frame, and the box of the part in
// view is shorter along the border than the whole projection's box clamped to it). From dense
// samples of its 12 edges kept when they fall inside the image (the outline of the part in view is
// made of those edges and the image border, which the samples reach within 2 mm on the edge);
// std::nullopt when none falls inside.
inline std::optional<Detection2D> boxInImage(const gapf::Obstacle& o, const CameraIntrinsics& k, const Transform& T_W_C) {
  const Transform T_C_W = T_W_C.inverse();
  Detection2D d{1e300, 1e300, -1e300, -1e300, o.cls, o.confidence};
  bool any = false;
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) {
      if (std::popcount(static_cast<unsigned>(a ^ b)) != 1) continue;  // an edge joins corners differing in one axis
      const Vec3 pa = o.p_W + Vec3((a & 1) ? 1 : -1, (a & 2) ? 1 : -1, (a & 4) ? 1 : -1).cwiseProduct(o.half_extents);
      const Vec3 pb = o.p_W + Vec3((b & 1) ? 1 : -1, (b & 2) ? 1 : -1, (b & 4) ? 1 : -1).cwiseProduct(o.half_extents);
      const int n = std::max(1, static_cast<int>((pb - pa).norm() / 0.002));
      for (int i = 0; i <= n; ++i) {
        const auto px = k.project(T_C_W * (pa + (pb - pa) * (static_cast<double>(i) / n)));
        if (!px) return std::nullopt;
        if (px->x() < 0.0 || px->y() < 0.0 || px->x() > k.width || px->y() > k.height) continue;
        any = true;
        d.x1 = std::min(d.x1, px->x()), d.x2 = std::max(d.x2, px->x());
        d.y1 = std::min(d.y1, px->y()), d.y2 = std::max(d.y2, px->y());
      }
    }
  if (!any) return std::nullopt;
  return d;
}

// The box of any point set (dense samples of a shape that has no gapf::Obstacle form).
inline std::optional<Detection2D> boxOfPoints(const std::vector<Vec3>& pts, ObstacleClass cls, double conf,
                                              const CameraIntrinsics& k, const Transform& T_W_C) {
  const Transform T_C_W = T_W_C.inverse();
  Detection2D d{1e300, 1e300, -1e300, -1e300, cls, conf};
  for (const Vec3& p : pts) {
    auto px = k.project(T_C_W * p);
    if (!px) return std::nullopt;
    d.x1 = std::min(d.x1, px->x());
    d.x2 = std::max(d.x2, px->x());
    d.y1 = std::min(d.y1, px->y());
    d.y2 = std::max(d.y2, px->y());
  }
  return d;
}

// A tree: trunk from (x, y, 0) up to a vertical spheroid crown (semi-axes a, a, b) centred at c.
inline std::vector<Vec3> spheroidTree(const Vec3& c, double a, double b) {
  std::vector<Vec3> pts{Vec3(c.x(), c.y(), 0.0)};
  for (int i = 0; i <= 180; ++i)
    for (int j = 0; j < 360; ++j) {
      const double th = M_PI * i / 180.0, ph = 2 * M_PI * j / 360.0;
      pts.push_back(c + Vec3(a * std::sin(th) * std::cos(ph), a * std::sin(th) * std::sin(ph), b * std::cos(th)));
    }
  return pts;
}

// A road sign: a thin post from `base` and a flat plate w x h whose top is at `top`, facing
// `facing_deg` (clockwise from north).
inline std::vector<Vec3> signPoints(const Vec3& base, double top, double w, double h, double facing_deg) {
  const double f = facing_deg * M_PI / 180.0;
  const Vec3 across(std::cos(f), -std::sin(f), 0.0);  // horizontal, perpendicular to the facing
  std::vector<Vec3> pts{base, base + Vec3(0, 0, top)};
  for (double s : {-0.5, 0.5})
    for (double z : {top - h, top}) pts.push_back(base + Vec3(0, 0, z) + s * w * across);
  return pts;
}

inline bool insideImage(const Detection2D& d, const CameraIntrinsics& k, double margin = 2.0) {
  return d.x1 > margin && d.y1 > margin && d.x2 < k.width - margin && d.y2 < k.height - margin;
}

inline gapf::Obstacle column(ObstacleClass cls, Vec3 base, double r, double h, double conf = 0.9) {
  return gapf::testing::columnAt(cls, base, r, h, conf);
}
inline gapf::Obstacle tree(Vec3 centre, double r, double conf = 0.9) {
  return gapf::testing::sphereAt(ObstacleClass::Tree, centre, r, conf);
}
inline gapf::Obstacle building(Vec3 centre, Vec3 half, double conf = 0.9) {
  return gapf::testing::boxAt(ObstacleClass::Building, centre, half, conf);
}

// Ground point under the object (the lifted foot), and its top height.
inline Vec3 footOf(const gapf::Obstacle& o) {
  return {o.p_W.x(), o.p_W.y(), 0.0};
}
inline double topOf(const gapf::Obstacle& o) { return o.bounds().max.z(); }

}  // namespace gapf::mapping::test
