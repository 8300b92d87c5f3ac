#include "gapf/mapping/lifting.hpp"

#include "gapf/mapping/levenberg_marquardt.hpp"
#include "gapf/mapping/params.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace gapf::mapping {

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Bounds {
  double x1 = 1e300, y1 = 1e300, x2 = -1e300, y2 = -1e300;
  void add(double u, double v) {
    x1 = std::min(x1, u);
    x2 = std::max(x2, u);
    y1 = std::min(y1, v);
    y2 = std::max(y2, v);
  }
};

// Adds the projection of p_W; false if it is behind the camera.
bool addPoint(Bounds& b, const Vec3& p_W, const CameraIntrinsics& k, const Transform& T_C_W) {
  auto px = k.project(T_C_W * p_W);
  if (!px) return false;
  b.add(px->x(), px->y());
  return true;
}

// Exact image extent of a sphere along one image axis: the planes through the camera centre that
// contain an image line x/z = a and touch the sphere satisfy
//   (s_z^2 - r^2) a^2 - 2 s_x s_z a + (s_x^2 - r^2) = 0.
void sphereAxis(double s_x, double s_z, double r, double& a_lo, double& a_hi) {
  const double A = s_z * s_z - r * r;
  const double root = r * std::sqrt(std::max(0.0, s_x * s_x + s_z * s_z - r * r));
  a_lo = (s_x * s_z - root) / A;
  a_hi = (s_x * s_z + root) / A;
}

}  // namespace

std::optional<PixelBox> projectedBox(const gapf::Obstacle& o, const CameraIntrinsics& k,
                                     const Transform& T_W_C, std::optional<double> trunk_to_z) {
  const Transform T_C_W = T_W_C.inverse();
  Bounds b;
  switch (o.shape) {
    case gapf::Shape::Sphere: {
      const Vec3 s = T_C_W * o.p_W;
      if (s.z() <= o.radius * 1.001) return std::nullopt;
      double a0, a1, b0, b1;
      sphereAxis(s.x(), s.z(), o.radius, a0, a1);
      sphereAxis(s.y(), s.z(), o.radius, b0, b1);
      b.add(k.cx + k.fx * a0, k.cy + k.fy * b0);
      b.add(k.cx + k.fx * a1, k.cy + k.fy * b1);
      if (trunk_to_z && *trunk_to_z < o.p_W.z() &&
          !addPoint(b, Vec3(o.p_W.x(), o.p_W.y(), *trunk_to_z), k, T_C_W))
        return std::nullopt;
      break;
    }
    case gapf::Shape::Column: {
      constexpr int kN = 64;
      for (int i = 0; i < kN; ++i) {
        const double a = 2.0 * M_PI * i / kN;
        const Vec3 rim = o.p_W + o.radius * Vec3(std::cos(a), std::sin(a), 0.0);
        if (!addPoint(b, rim, k, T_C_W) || !addPoint(b, rim + Vec3(0, 0, o.height), k, T_C_W))
          return std::nullopt;
      }
      break;
    }
    case gapf::Shape::Box: {
      for (int i = 0; i < 8; ++i) {
        const Vec3 sgn((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        if (!addPoint(b, o.p_W + sgn.cwiseProduct(o.half_extents), k, T_C_W)) return std::nullopt;
      }
      break;
    }
  }
  return PixelBox{b.x1, b.y1, b.x2, b.y2};
}

namespace {

// The lifting model's image box: what the fit matches against the detection. Trees: a spheroid
// crown on a trunk. Signs: a flat plate 2r wide and 0.75 x 2r high (the usual proportions) whose
// top is at h, facing the camera (its orientation is unknown; facing the camera is the widest
// silhouette), on a post from the ground. Poles: a column. Buildings: a square box.
std::optional<PixelBox> modelBox(ObstacleClass cls, const Vec3& foot, double r, double h, double aspect,
                                 const CameraIntrinsics& k, const Transform& T_W_C, bool* trunk_hidden = nullptr) {
  if (trunk_hidden) *trunk_hidden = false;
  if (cls == ObstacleClass::Sign) {
    const Vec3 c = T_W_C.translation();
    Eigen::Vector2d view = (foot - c).head<2>();
    view = view.norm() > 1e-9 ? Eigen::Vector2d(view.normalized()) : Eigen::Vector2d(0, 1);
    const Vec3 across(-view.y(), view.x(), 0.0);  // horizontal, perpendicular to the view
    const double plate_h = std::min(h, 1.5 * r);
    const Transform T_C_W = T_W_C.inverse();
    Bounds b;
    for (const Vec3& p : {Vec3(foot), Vec3(foot + Vec3(0, 0, h - plate_h) + r * across),
                          Vec3(foot + Vec3(0, 0, h - plate_h) - r * across), Vec3(foot + Vec3(0, 0, h) + r * across),
                          Vec3(foot + Vec3(0, 0, h) - r * across)})
      if (!addPoint(b, p, k, T_C_W)) return std::nullopt;
    return PixelBox{b.x1, b.y1, b.x2, b.y2};
  }
  if (cls == ObstacleClass::Tree) {
    const double b = aspect * r;
    const Vec3 centre = foot + Vec3(0, 0, std::max(h - b, b));
    auto box = projectedSpheroidBox(centre, r, b, k, T_W_C);
    auto base = k.project(T_W_C.inverse() * foot);  // the trunk's foot
    if (!box || !base) return std::nullopt;
    if (trunk_hidden)
      *trunk_hidden = base->x() > box->x1 && base->x() < box->x2 && base->y() > box->y1 && base->y() < box->y2;
    box->x1 = std::min(box->x1, base->x());
    box->x2 = std::max(box->x2, base->x());
    box->y1 = std::min(box->y1, base->y());
    box->y2 = std::max(box->y2, base->y());
    return box;
  }
  LiftedObservation t;
  t.cls = cls;
  t.foot_W = foot;
  t.radius = r;
  t.height = h;
  return projectedBox(t.toObstacle(), k, T_W_C);
}

}  // namespace

std::optional<PixelBox> projectedSpheroidBox(const Vec3& m, double a, double b, const CameraIntrinsics& k,
                                             const Transform& T_W_C) {
  // Image conic of a quadric: C* = P Q* P^T with the dual quadric Q* = T diag(a^2, a^2, b^2, -1) T^T
  // (T translates to the centre). The image lines u = const tangent to it solve
  // C*_33 u^2 - 2 C*_13 u + C*_11 = 0 (and likewise for v).
  const Transform T_C_W = T_W_C.inverse();
  const Vec3 m_C = T_C_W * m;
  // Whole spheroid in front of the camera: its bounding sphere radius is max(a, b).
  if (m_C.z() <= std::max(a, b) * 1.001) return std::nullopt;
  Eigen::Matrix<double, 3, 4> P;
  Eigen::Matrix3d K;
  K << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  P.leftCols<3>() = K * T_C_W.linear();
  P.col(3) = K * T_C_W.translation();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 3) = m;
  const Eigen::Matrix4d Qs = T * Eigen::Vector4d(a * a, a * a, b * b, -1.0).asDiagonal() * T.transpose();
  const Eigen::Matrix3d C = P * Qs * P.transpose();
  auto roots = [&](int i, double& lo, double& hi) {
    const double A = C(2, 2), B = -2.0 * C(i, 2), D = C(i, i);
    const double disc = B * B - 4 * A * D;
    if (!(A != 0.0) || disc < 0.0) return false;
    const double s = std::sqrt(disc);
    lo = (-B - s) / (2 * A);
    hi = (-B + s) / (2 * A);
    if (lo > hi) std::swap(lo, hi);
    return true;
  };
  PixelBox box{};
  if (!roots(0, box.x1, box.x2) || !roots(1, box.y1, box.y2)) return std::nullopt;
  return box;
}

gapf::Obstacle LiftedObservation::toObstacle(const std::string& id) const {
  gapf::Obstacle o;
  o.id = id;
  o.cls = cls;
  o.confidence = confidence;
  switch (cls) {
    case ObstacleClass::Tree: {
      // Sphere of the crown's horizontal radius around the crown's centre (the crown's top is at
      // `height`); a bush lower than its width rests on the ground.
      const double b = canopy_aspect * radius;
      o.shape = gapf::Shape::Sphere;
      o.radius = radius;
      o.p_W = foot_W + Vec3(0, 0, std::max(height - b, b));
      break;
    }
    case ObstacleClass::Pole:
    case ObstacleClass::Sign:
      o.shape = gapf::Shape::Column;
      o.radius = radius;
      o.height = height;
      o.p_W = foot_W;
      break;
    case ObstacleClass::Building:
      // Axis-aligned approximation: a square footprint of half-width `radius`.
      o.shape = gapf::Shape::Box;
      o.half_extents = Vec3(radius, radius, 0.5 * height);
      o.p_W = foot_W + Vec3(0, 0, 0.5 * height);
      break;
  }
  return o;
}

Lifter::Lifter(const CameraIntrinsics& k, LiftConfig cfg, std::shared_ptr<const Terrain> terrain)
    : k_(k), cfg_(cfg), undistort_(k), terrain_(terrain ? std::move(terrain) : std::make_shared<FlatTerrain>(cfg.ground_z)) {
  k_.validate();
  checkParams(cfg_, "lift");  // the declared ranges (params.cpp)
}

namespace {

// The detection's box in undistorted pixels, and which of its edges the image border cut.
struct ImageBox {
  double uL = 0, uR = 0, vT = 0, vB = 0;
  bool cut_left = false, cut_right = false, cut_top = false, cut_bottom = false;

  int uncut() const { return 4 - int(cut_left) - int(cut_right) - int(cut_top) - int(cut_bottom); }
  Eigen::Vector2d centre() const { return {0.5 * (uL + uR), 0.5 * (vT + vB)}; }
  bool cut(int e) const {
    const bool c[4] = {cut_left, cut_right, cut_top, cut_bottom};
    return c[e];
  }
  // p on edge e (0 left, 1 right, 2 top, 3 bottom).
  bool onEdge(const Eigen::Vector2d& p, int e) const {
    switch (e) {
      case 0: return p.x() <= uL + 1e-6;
      case 1: return p.x() >= uR - 1e-6;
      case 2: return p.y() <= vT + 1e-6;
      default: return p.y() >= vB - 1e-6;
    }
  }
  // p on an edge the border cut: what lies beyond it is outside the image.
  bool onCutEdge(const Eigen::Vector2d& p) const {
    for (int e = 0; e < 4; ++e)
      if (cut(e) && onEdge(p, e)) return true;
    return false;
  }
  // Where centre() + s*dir leaves the box (the smallest positive s).
  Eigen::Vector2d exit(const Eigen::Vector2d& dir) const {
    const Eigen::Vector2d ctr = centre();
    double s = 1e300;
    if (dir.x() > 1e-12) s = std::min(s, (uR - ctr.x()) / dir.x());
    if (dir.x() < -1e-12) s = std::min(s, (uL - ctr.x()) / dir.x());
    if (dir.y() > 1e-12) s = std::min(s, (vB - ctr.y()) / dir.y());
    if (dir.y() < -1e-12) s = std::min(s, (vT - ctr.y()) / dir.y());
    return Eigen::Vector2d(ctr + s * dir);
  }
};

// The box's two ends along the vertical: the foot (nearest the nadir vanishing point) and the far end.
struct FootAndTop {
  Eigen::Vector2d foot_px, top_px;
  bool foot_below_camera = false;  // the vanishing point is inside the box: the object is right below
};

// Where the foot ray meets the ground.
struct GroundContact {
  Vec3 p0;                // the meeting point
  double g = 0.0;         // the ground's height there
  Eigen::Vector2d horiz;  // camera -> p0, horizontal
  double range0 = 0.0;    // |horiz|
};

// The direct estimate's footprint: the foot's centre and the radius at its depth.
struct Footprint {
  Vec3 foot;          // the footprint's centre (z: where the foot ray met the ground, or the DEM's there)
  double g_foot = 0;  // the ground under it
  double r = 0;
};

// The shape fit's residuals at q = (foot x, foot y, log radius, log height): the projected model box
// against the detection (cut edges one-sided), then kPriors priors: log height, log radius and,
// for trees, the clear height under the crown.
struct BoxResiduals {
  static constexpr Eigen::Index kPriors = 3;
  ObstacleClass cls;
  const ImageBox& box;
  const CameraIntrinsics& k;
  const Transform& T_W_C;
  const LiftConfig& cfg;
  const Terrain& ground;
  bool flat;
  double g;  // the ground where the foot ray met it (flat terrain)
  bool building_partial;
  double h_prior, r_prior;

  bool operator()(const Eigen::Vector4d& q, Eigen::VectorXd& res) const {
    bool hidden = false;
    const auto gq = flat ? std::optional<double>(g) : ground.heightAt(q[0], q[1]);
    if (!gq) return false;
    const auto mb = modelBox(cls, Vec3(q[0], q[1], *gq), std::exp(q[2]), std::exp(q[3]), cfg.tree_canopy_aspect, k,
                             T_W_C, &hidden);
    if (!mb) return false;
    // A cut edge only says that the object reaches at least to the border: a one-sided residual.
    std::vector<double> r_list;
    r_list.push_back(box.cut_left ? std::max(0.0, mb->x1 - box.uL) : mb->x1 - box.uL);
    r_list.push_back(box.cut_right ? std::max(0.0, box.uR - mb->x2) : mb->x2 - box.uR);
    r_list.push_back(box.cut_top ? std::max(0.0, mb->y1 - box.vT) : mb->y1 - box.vT);
    r_list.push_back(box.cut_bottom ? std::max(0.0, box.vB - mb->y2) : mb->y2 - box.vB);
    res.resize(static_cast<Eigen::Index>(r_list.size()) + kPriors);
    for (std::size_t i = 0; i < r_list.size(); ++i) res[static_cast<Eigen::Index>(i)] = r_list[i];
    // 1 px per e-fold of height and of radius. A partial building keeps the size of the part in
    // view (the fit only places it against the uncut edges): a free fit would grow the footprint
    // into the hidden part without evidence (README, "Boxes cut by the border").
    const double size_weight = building_partial ? 1000.0 : 1.0;
    res[res.size() - 3] = size_weight * (q[3] - std::log(h_prior));
    res[res.size() - 2] = size_weight * (q[2] - std::log(r_prior));
    // Trees: the clear height under the crown. Hidden trunk: about tree_clear_height_m. Visible:
    // anything up to tree_max_clear_height_m (near nadir a tall thin tree whose trunk leans out
    // of the crown fits the same box as a short one hiding its trunk; this keeps the plausible one).
    const double clear = std::exp(q[3]) - 2.0 * cfg.tree_canopy_aspect * std::exp(q[2]);
    res[res.size() - 1] = cls != ObstacleClass::Tree ? 0.0
                          : hidden ? cfg.tree_clear_height_weight * (clear - cfg.tree_clear_height_m)
                                   : cfg.tree_clear_height_weight * std::max(0.0, clear - cfg.tree_max_clear_height_m);
    return true;
  }
  // RMS of the box residuals alone.
  static double rms(const Eigen::VectorXd& res) {
    const Eigen::Index n = res.size() - kPriors;
    return n > 0 ? std::sqrt(res.head(n).squaredNorm() / static_cast<double>(n)) : 0.0;
  }
};

// The steps of one lift (README "Lifting"), in the order Lifter::lift runs them. A step that can
// reject the detection returns why.
class LiftSteps {
 public:
  LiftSteps(const CameraIntrinsics& k, const LiftConfig& cfg, const Terrain& ground, const Detection2D& d,
            const Transform& T_W_C)
      : k_(k), cfg_(cfg), ground_(ground), flat_(ground.isFlat()), d_(d), T_W_C_(T_W_C), c_(T_W_C.translation()),
        R_(T_W_C.linear()) {}

  std::optional<std::string> checkDetection() const {
    if (!std::isfinite(d_.x1) || !std::isfinite(d_.y1) || !std::isfinite(d_.x2) || !std::isfinite(d_.y2))
      return "box has non-finite coordinates";
    if (d_.x2 - d_.x1 < cfg_.min_box_px || d_.y2 - d_.y1 < cfg_.min_box_px) return "box too small";
    if (!(d_.confidence > 0.0 && d_.confidence <= 1.0)) return "confidence outside (0, 1]";
    return std::nullopt;
  }

  // std::nullopt when the box degenerates after undistortion.
  std::optional<ImageBox> undistortBox(const Undistorter& undistort) const {
    ImageBox b;
    // Edges cut by the image border carry no information about the object's extent.
    const double m = cfg_.border_margin_px;
    b.cut_left = d_.x1 <= m;
    b.cut_right = d_.x2 >= k_.width - m;
    b.cut_top = d_.y1 <= m;
    b.cut_bottom = d_.y2 >= k_.height - m;
    // Undistort the edge midpoints: the undistorted box is spanned by them (an approximation that
    // is exact without distortion).
    const double xm = 0.5 * (d_.x1 + d_.x2), ym = 0.5 * (d_.y1 + d_.y2);
    const auto und = undistort.undistort(std::vector<Eigen::Vector2d>{{d_.x1, ym}, {d_.x2, ym}, {xm, d_.y1}, {xm, d_.y2}});
    b.uL = und[0].x();
    b.uR = und[1].x();
    b.vT = und[2].y();
    b.vB = und[3].y();
    if (!(b.uR > b.uL && b.vB > b.vT)) return std::nullopt;
    return b;
  }

  bool cameraAboveGround() const {
    const auto g_cam = ground_.heightAt(c_.x(), c_.y());
    return !(g_cam && c_.z() <= *g_cam + 0.1);
  }

  // Where all verticals meet in the image; std::nullopt when the camera does not look down.
  std::optional<Eigen::Vector2d> nadirVanishingPoint() const {
    const Vec3 down_C = R_.transpose() * Vec3(0, 0, -1);
    if (!(down_C.z() > 1e-6)) return std::nullopt;
    return Eigen::Vector2d(k_.cx + k_.fx * down_C.x() / down_C.z(), k_.cy + k_.fy * down_C.y() / down_C.z());
  }

  // The foot: the box end nearest the nadir vanishing point. In an oblique view that is the bottom
  // edge; looking straight down it is the edge facing the principal point; with the vanishing
  // point inside the box the object is right below.
  static FootAndTop findFoot(const ImageBox& b, const std::optional<Eigen::Vector2d>& vn) {
    const Eigen::Vector2d ctr = b.centre();
    FootAndTop f{{ctr.x(), b.vB}, {ctr.x(), b.vT}, false};
    if (!vn) return f;
    if (vn->x() >= b.uL && vn->x() <= b.uR && vn->y() >= b.vT && vn->y() <= b.vB) {
      f.foot_px = *vn;
      f.foot_below_camera = true;
    } else {
      const Eigen::Vector2d dir = (*vn - ctr).normalized();
      f.foot_px = b.exit(dir);
      f.top_px = b.exit(-dir);
    }
    return f;
  }

  // A building shown only in part. A cut edge that is neither the foot's nor the far end's hides
  // the object's width; buildings are wide, so the centre line is a poor guide: only their top may
  // be cut, and only in views where the top is the far end (the vanishing point below the box).
  bool partialBuilding(const ImageBox& b, const FootAndTop& f, const std::optional<Eigen::Vector2d>& vn) const {
    if (d_.cls != ObstacleClass::Building) return false;
    bool side_cut = false;
    for (int e = 0; e < 4; ++e) side_cut = side_cut || (b.cut(e) && !b.onEdge(f.foot_px, e) && !b.onEdge(f.top_px, e));
    const bool top_is_far = vn && vn->y() > b.vB;
    return side_cut || b.cut_left || b.cut_right || b.cut_bottom || (b.cut_top && !top_is_far);
  }

  std::optional<std::string> checkBorderCuts(const ImageBox& b, const FootAndTop& f, bool building_partial) const {
    if (b.onCutEdge(f.foot_px) && cfg_.reject_truncated_foot) return "the object's foot is outside the image";
    if (building_partial && cfg_.reject_building_side_cut) return "building cut at the side by the image border";
    const int min_uncut = building_partial ? std::min(cfg_.min_uncut_edges, cfg_.partial_building_min_uncut_edges)
                                           : cfg_.min_uncut_edges;
    if (b.uncut() < min_uncut) return "too much of the object is outside the image";
    return std::nullopt;
  }

  std::optional<std::string> meetGround(const FootAndTop& f, GroundContact& out) const {
    const Vec3 ray_foot = R_ * k_.ray(f.foot_px);
    if (ray_foot.z() > -cfg_.min_ray_depression) return "foot ray does not hit the ground in front of the camera";
    bool left_data = false;
    const auto hit = ground_.intersect(c_, ray_foot, searchLimit(ray_foot, cfg_.max_range_m), &left_data);
    if (!hit)
      return left_data ? "foot ray leaves the terrain's data (DEM)"
             : flat_   ? "foot ray does not hit the ground in front of the camera"
                       : "beyond the maximum range";
    out.p0 = *hit;
    out.g = flat_ ? *ground_.heightAt(out.p0.x(), out.p0.y()) : out.p0.z();
    out.horiz = (out.p0 - c_).head<2>();
    out.range0 = out.horiz.norm();
    if (out.range0 > cfg_.max_range_m) return "beyond the maximum range";
    return std::nullopt;
  }

  // Width at the foot's depth along the optical axis. Verticals lean towards the nadir vanishing
  // point, so a tall thin object's box is wider than the object by the lean of its axis (the
  // horizontal offset between the foot and the far end): take that off, keeping at least a quarter.
  Footprint footprint(const ImageBox& b, const FootAndTop& f, const GroundContact& gc, bool building_partial) const {
    const double depth = (R_.transpose() * (gc.p0 - c_)).z();
    // Trees and signs stand on a thin trunk / post: the foot ray meets the ground at their axis.
    const bool thin_foot = d_.cls == ObstacleClass::Tree || d_.cls == ObstacleClass::Sign;
    const double lean_px = f.foot_below_camera ? 0.0 : std::abs(f.foot_px.x() - f.top_px.x());
    // A partial building's visible width is the lower bound we keep: no lean correction.
    const double width_px = building_partial ? b.uR - b.uL : std::max(0.25 * (b.uR - b.uL), (b.uR - b.uL) - lean_px);
    Footprint fp;
    fp.r = std::max(cfg_.min_radius_m, 0.5 * width_px * depth / k_.fx);
    // The foot ray grazes the near side of a column's or box's base: its centre lies one radius
    // further along the horizontal viewing direction.
    fp.foot = gc.p0;
    if (!thin_foot && gc.range0 > 1e-6) fp.foot.head<2>() += fp.r * gc.horiz / gc.range0;
    // The ground under the shifted foot (a column's or box's centre): on a slope not the ray's.
    if (!flat_) fp.foot.z() = ground_.heightAt(fp.foot.x(), fp.foot.y()).value_or(gc.g);
    fp.g_foot = flat_ ? gc.g : fp.foot.z();
    return fp;
  }

  // Buildings: the ground points under the image box's corners (LiftedObservation::ground_box);
  // empty when a corner ray misses the ground.
  Eigen::AlignedBox2d buildingGroundBox(const ImageBox& b) const {
    Eigen::AlignedBox2d gb;
    // A cut edge is moved out by the image's size: the part outside the image may hold the base.
    const double l = b.cut_left ? b.uL - k_.width : b.uL, r = b.cut_right ? b.uR + k_.width : b.uR;
    const double t = b.cut_top ? b.vT - k_.height : b.vT, bo = b.cut_bottom ? b.vB + k_.height : b.vB;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(l, t), Eigen::Vector2d(r, t), Eigen::Vector2d(r, bo), Eigen::Vector2d(l, bo)}) {
      const Vec3 ray = R_ * k_.ray(px);
      const auto corner = ray.z() > -cfg_.min_ray_depression ? std::nullopt
                                                             : ground_.intersect(c_, ray, searchLimit(ray, 3.0 * cfg_.max_range_m));
      if (!corner) return Eigen::AlignedBox2d();
      gb.extend(corner->head<2>());
    }
    return gb;
  }

  // Height from the oblique view: where the far end's ray meets the vertical line through the
  // foot (closest approach). std::nullopt where the view does not determine it.
  std::optional<double> heightFromFarEnd(const FootAndTop& f, bool top_cut, const Vec3& foot) const {
    const Vec3 ray_top = R_ * k_.ray(f.top_px);
    const double sin_from_vertical = ray_top.head<2>().norm();
    if (f.foot_below_camera || top_cut || !(sin_from_vertical > std::sin(cfg_.min_top_ray_angle_deg * kDeg)))
      return std::nullopt;
    const Vec3 e = Vec3::UnitZ();
    const Vec3 w0 = foot - c_;
    const double b = e.dot(ray_top), dd = e.dot(w0), ee = ray_top.dot(w0);
    const double denom = 1.0 - b * b;
    if (!(denom > 1e-9)) return std::nullopt;
    const double lambda = (b * ee - dd) / denom;
    const double mu = (ee - b * dd) / denom;
    if (mu > 0.0 && lambda > 0.1 && lambda <= cfg_.max_height_m) return lambda;
    return std::nullopt;
  }

  BoxResiduals residuals(const ImageBox& b, const GroundContact& gc, bool building_partial,
                         const LiftedObservation& obs) const {
    return BoxResiduals{d_.cls, b, k_, T_W_C_, cfg_, ground_, flat_, gc.g, building_partial, obs.height, obs.radius};
  }

  // The Levenberg-Marquardt shape fit (levenberg_marquardt.hpp) from the direct estimate and, for
  // trees, from a crown hiding its trunk. The best fit replaces the estimate in obs when its box
  // matches within refine_max_rms_px and it stays within range and height.
  void refine(const BoxResiduals& residuals, const Eigen::VectorXd& res, const ImageBox& b, const GroundContact& gc,
              LiftedObservation& obs) const {
    LmProblem<4> problem;
    problem.residuals = residuals;
    problem.step = [&](int j) { return j < 2 ? 1e-4 * std::max(1.0, gc.range0) : 1e-5; };
    problem.iterations = cfg_.refine_iterations;

    const Eigen::Vector4d q(obs.foot_W.x(), obs.foot_W.y(), std::log(obs.radius), std::log(obs.height));
    std::vector<Eigen::Vector4d> starts{q};
    if (d_.cls == ObstacleClass::Tree)
      if (auto s = hiddenTrunkStart(b, obs)) starts.push_back(*s);
    double best_cost = 1e300;
    Eigen::Vector4d best_q = q;
    Eigen::VectorXd best_res = res;
    for (const auto& s0 : starts) {
      Eigen::Vector4d qs = s0;
      Eigen::VectorXd rs;
      if (!residuals(qs, rs) || rs.size() != res.size()) continue;
      const double cost = levenbergMarquardt(problem, qs, rs);
      if (cost < best_cost) {
        best_cost = cost;
        best_q = qs;
        best_res = rs;
      }
    }
    const double rms = BoxResiduals::rms(best_res);
    const double range_fit = (Eigen::Vector2d(best_q[0], best_q[1]) - c_.head<2>()).norm();
    const auto g_fit = flat_ ? std::optional<double>(gc.g) : ground_.heightAt(best_q[0], best_q[1]);
    if (g_fit && rms <= cfg_.refine_max_rms_px && range_fit <= cfg_.max_range_m && std::exp(best_q[3]) <= cfg_.max_height_m) {
      obs.foot_W = Vec3(best_q[0], best_q[1], *g_fit);
      obs.radius = std::max(cfg_.min_radius_m, std::exp(best_q[2]));
      obs.height = std::exp(best_q[3]);
      obs.fit_rms_px = rms;
    }
  }

 private:
  // Over a DEM the ray search stops a little beyond the lifting range (nothing further is kept).
  double searchLimit(const Vec3& ray, double range) const {
    const double horiz = ray.head<2>().norm();
    return flat_ || horiz < 1e-9 ? std::numeric_limits<double>::infinity() : (range + 1.0) / horiz;
  }

  // A second start for crowns that hide their trunk: the box centre's ray meets the height of a
  // crown centre with the prior clear height under it.
  std::optional<Eigen::Vector4d> hiddenTrunkStart(const ImageBox& b, const LiftedObservation& obs) const {
    const Vec3 ray_c = R_ * k_.ray(b.centre());
    const double zc = obs.foot_W.z() + cfg_.tree_clear_height_m + cfg_.tree_canopy_aspect * obs.radius;
    if (!(ray_c.z() < -1e-6 && c_.z() > zc)) return std::nullopt;
    const Vec3 pc = c_ + (zc - c_.z()) / ray_c.z() * ray_c;
    const double depth_c = (R_.transpose() * (pc - c_)).z();
    const double rc = std::max(cfg_.min_radius_m, 0.5 * (b.uR - b.uL) * depth_c / k_.fx);
    return Eigen::Vector4d(pc.x(), pc.y(), std::log(rc), std::log(cfg_.tree_clear_height_m + 2.0 * cfg_.tree_canopy_aspect * rc));
  }

  const CameraIntrinsics& k_;
  const LiftConfig& cfg_;
  const Terrain& ground_;
  const bool flat_;
  const Detection2D& d_;
  const Transform& T_W_C_;
  const Vec3 c_;
  const Eigen::Matrix3d R_;
};

}  // namespace

LiftResult Lifter::lift(const Detection2D& d, const Transform& T_W_C, int frame_index) const {
  auto reject = [](std::string why) { return LiftResult{std::nullopt, std::move(why)}; };
  const LiftSteps step(k_, cfg_, *terrain_, d, T_W_C);
  if (auto why = step.checkDetection()) return reject(*why);
  const auto box = step.undistortBox(undistort_);
  if (!box) return reject("box degenerates after undistortion");
  if (!step.cameraAboveGround()) return reject("camera at or below the ground plane");

  const auto vn = step.nadirVanishingPoint();
  const FootAndTop ends = LiftSteps::findFoot(*box, vn);
  const bool building_partial = step.partialBuilding(*box, ends, vn);
  if (auto why = step.checkBorderCuts(*box, ends, building_partial)) return reject(*why);
  GroundContact contact;
  if (auto why = step.meetGround(ends, contact)) return reject(*why);
  Footprint fp = step.footprint(*box, ends, contact, building_partial);

  LiftedObservation obs;
  obs.cls = d.cls;
  obs.confidence = d.confidence;
  obs.frame_index = frame_index;
  obs.truncated = box->uncut() < 4;
  obs.box_px = {box->uL, box->vT, box->uR, box->vB};
  obs.edge_cut = {box->cut_left, box->cut_top, box->cut_right, box->cut_bottom};
  obs.camera = k_;
  obs.T_W_C = T_W_C;
  if (d.cls == ObstacleClass::Building) obs.ground_box = step.buildingGroundBox(*box);
  obs.canopy_aspect = cfg_.tree_canopy_aspect;

  const double h_default = cfg_.default_height_m[static_cast<std::size_t>(d.cls)];
  const bool top_cut = box->onCutEdge(ends.top_px);
  const auto h_measured = step.heightFromFarEnd(ends, top_cut, fp.foot);
  obs.height_measured = h_measured.has_value();
  const double h = h_measured.value_or(h_default);
  if (d.cls == ObstacleClass::Tree && !obs.height_measured) fp.r = std::min(fp.r, 0.5 * h / cfg_.tree_canopy_aspect);
  obs.foot_W = Vec3(fp.foot.x(), fp.foot.y(), fp.g_foot);
  obs.radius = fp.r;
  obs.height = h;

  // Residuals of the projected model box against the detection, plus weak priors that only
  // matter where the view does not determine the shape.
  const BoxResiduals residuals = step.residuals(*box, contact, building_partial, obs);
  Eigen::VectorXd res;
  const Eigen::Vector4d q(obs.foot_W.x(), obs.foot_W.y(), std::log(obs.radius), std::log(obs.height));
  if (!residuals(q, res)) return reject("object would extend behind the camera");
  obs.fit_rms_px = BoxResiduals::rms(res);
  if (cfg_.refine && res.size() > BoxResiduals::kPriors + 1) step.refine(residuals, res, *box, contact, obs);

  // The far end outside the image: the object reaches at least to the border, and may well be
  // as tall as its class usually is (err on the safe side).
  if (top_cut) obs.height = std::max(obs.height, h_default);
  obs.range_m = (obs.foot_W - T_W_C.translation()).head<2>().norm();
  obs.camera_W = T_W_C.translation();
  return LiftResult{obs, {}};
}

}  // namespace gapf::mapping
