#include "gapf/mapping/lifting.hpp"

#include "gapf/mapping/levenberg_marquardt.hpp"
#include "gapf/mapping/params.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

LiftResult Lifter::lift(const Detection2D& d, const Transform& T_W_C, int frame_index) const {
  auto reject = [](std::string why) { return LiftResult{std::nullopt, std::move(why)}; };
  if (!std::isfinite(d.x1) || !std::isfinite(d.y1) || !std::isfinite(d.x2) || !std::isfinite(d.y2))
    return reject("box has non-finite coordinates");
  if (d.x2 - d.x1 < cfg_.min_box_px || d.y2 - d.y1 < cfg_.min_box_px) return reject("box too small");
  if (!(d.confidence > 0.0 && d.confidence <= 1.0)) return reject("confidence outside (0, 1]");

  // Edges cut by the image border carry no information about the object's extent.
  const double m = cfg_.border_margin_px;
  const bool cut_left = d.x1 <= m, cut_right = d.x2 >= k_.width - m;
  const bool cut_top = d.y1 <= m, cut_bottom = d.y2 >= k_.height - m;

  // Undistort the edge midpoints: the undistorted box is spanned by them (an approximation that is
  // exact without distortion).
  const double xm = 0.5 * (d.x1 + d.x2), ym = 0.5 * (d.y1 + d.y2);
  const auto und = undistort_.undistort(std::vector<Eigen::Vector2d>{
      {d.x1, ym}, {d.x2, ym}, {xm, d.y1}, {xm, d.y2}});
  const double uL = und[0].x(), uR = und[1].x(), vT = und[2].y(), vB = und[3].y();
  if (!(uR > uL && vB > vT)) return reject("box degenerates after undistortion");

  const Vec3 c = T_W_C.translation();
  const Eigen::Matrix3d R = T_W_C.linear();
  const Terrain& ground = *terrain_;
  const bool flat = ground.isFlat();
  if (const auto g_cam = ground.heightAt(c.x(), c.y()); g_cam && c.z() <= *g_cam + 0.1)
    return reject("camera at or below the ground plane");
  constexpr double kNoLimit = std::numeric_limits<double>::infinity();
  // Over a DEM the ray search stops a little beyond the lifting range (nothing further is kept).
  auto searchLimit = [&](const Vec3& ray, double range) {
    const double horiz = ray.head<2>().norm();
    return flat || horiz < 1e-9 ? kNoLimit : (range + 1.0) / horiz;
  };

  // The foot: the box end nearest the nadir vanishing point (where all verticals meet in the
  // image). In an oblique view that is the bottom edge; looking straight down it is the edge
  // facing the principal point; with the vanishing point inside the box the object is right below.
  const Eigen::Vector2d ctr(0.5 * (uL + uR), 0.5 * (vT + vB));
  const Vec3 down_C = R.transpose() * Vec3(0, 0, -1);
  Eigen::Vector2d foot_px(ctr.x(), vB), top_px(ctr.x(), vT);
  bool foot_below_camera = false;
  auto boxExit = [&](const Eigen::Vector2d& dir) {
    // ctr + s*dir leaves the box [uL,uR]x[vT,vB] at the smallest positive s.
    double s = 1e300;
    if (dir.x() > 1e-12) s = std::min(s, (uR - ctr.x()) / dir.x());
    if (dir.x() < -1e-12) s = std::min(s, (uL - ctr.x()) / dir.x());
    if (dir.y() > 1e-12) s = std::min(s, (vB - ctr.y()) / dir.y());
    if (dir.y() < -1e-12) s = std::min(s, (vT - ctr.y()) / dir.y());
    return Eigen::Vector2d(ctr + s * dir);
  };
  if (down_C.z() > 1e-6) {
    const Eigen::Vector2d vn(k_.cx + k_.fx * down_C.x() / down_C.z(), k_.cy + k_.fy * down_C.y() / down_C.z());
    if (vn.x() >= uL && vn.x() <= uR && vn.y() >= vT && vn.y() <= vB) {
      foot_px = vn;
      foot_below_camera = true;
    } else {
      const Eigen::Vector2d dir = (vn - ctr).normalized();
      foot_px = boxExit(dir);
      top_px = boxExit(-dir);
    }
  }
  // Is the foot on a cut edge? Then the object's base is outside the image.
  const bool foot_cut = (cut_bottom && foot_px.y() >= vB - 1e-6) || (cut_top && foot_px.y() <= vT + 1e-6) ||
                        (cut_left && foot_px.x() <= uL + 1e-6) || (cut_right && foot_px.x() >= uR - 1e-6);
  if (foot_cut && cfg_.reject_truncated_foot) return reject("the object's foot is outside the image");
  const int uncut = 4 - int(cut_left) - int(cut_right) - int(cut_top) - int(cut_bottom);
  // A cut edge that is neither the foot's nor the far end's hides the object's width. For a
  // building (many metres wide) that leaves its footprint undetermined.
  auto onEdge = [&](const Eigen::Vector2d& p, int e) {
    switch (e) {
      case 0: return p.x() <= uL + 1e-6;
      case 1: return p.x() >= uR - 1e-6;
      case 2: return p.y() <= vT + 1e-6;
      default: return p.y() >= vB - 1e-6;
    }
  };
  const bool cut[4] = {cut_left, cut_right, cut_top, cut_bottom};
  bool side_cut = false;
  for (int e = 0; e < 4; ++e) side_cut = side_cut || (cut[e] && !onEdge(foot_px, e) && !onEdge(top_px, e));
  // Buildings are wide, so the centre line is a poor guide: only their top may be cut, and only
  // in views where the top is the far end (the nadir vanishing point below the box).
  const bool top_is_far = down_C.z() > 1e-6 && k_.cy + k_.fy * down_C.y() / down_C.z() > vB;
  const bool building_partial = d.cls == ObstacleClass::Building &&
                                (side_cut || cut_left || cut_right || cut_bottom || (cut_top && !top_is_far));
  if (building_partial && cfg_.reject_building_side_cut) return reject("building cut at the side by the image border");
  const int min_uncut = building_partial ? std::min(cfg_.min_uncut_edges, cfg_.partial_building_min_uncut_edges)
                                         : cfg_.min_uncut_edges;
  if (uncut < min_uncut) return reject("too much of the object is outside the image");

  const Vec3 ray_foot = R * k_.ray(foot_px);
  if (ray_foot.z() > -cfg_.min_ray_depression) return reject("foot ray does not hit the ground in front of the camera");
  bool left_data = false;
  const auto hit = ground.intersect(c, ray_foot, searchLimit(ray_foot, cfg_.max_range_m), &left_data);
  if (!hit)
    return reject(left_data ? "foot ray leaves the terrain's data (DEM)"
                  : flat    ? "foot ray does not hit the ground in front of the camera"
                            : "beyond the maximum range");
  const Vec3 p0 = *hit;
  const double g = flat ? *ground.heightAt(p0.x(), p0.y()) : p0.z();  // the ground where the foot ray meets it
  const Eigen::Vector2d horiz = (p0 - c).head<2>();
  const double range0 = horiz.norm();
  if (range0 > cfg_.max_range_m) return reject("beyond the maximum range");

  // Width at the foot's depth along the optical axis. Verticals lean towards the nadir vanishing
  // point, so a tall thin object's box is wider than the object by the lean of its axis (the
  // horizontal offset between the foot and the far end): take that off, keeping at least a quarter.
  const double depth = (R.transpose() * (p0 - c)).z();
  const bool tree = d.cls == ObstacleClass::Tree;
  // Trees and signs stand on a thin trunk / post: the foot ray meets the ground at their axis.
  const bool thin_foot = tree || d.cls == ObstacleClass::Sign;
  const double lean_px = foot_below_camera ? 0.0 : std::abs(foot_px.x() - top_px.x());
  // A partial building's visible width is the lower bound we keep: no lean correction.
  const double width_px = building_partial ? uR - uL : std::max(0.25 * (uR - uL), (uR - uL) - lean_px);
  double r = std::max(cfg_.min_radius_m, 0.5 * width_px * depth / k_.fx);
  // The foot ray grazes the near side of a column's or box's base: its centre lies one radius
  // further along the horizontal viewing direction. A tree's foot is its (thin) trunk.
  Vec3 foot = p0;
  if (!thin_foot && range0 > 1e-6) foot.head<2>() += r * horiz / range0;
  // The ground under the shifted foot (a column's or box's centre): on a slope not the ray's.
  if (!flat) foot.z() = ground.heightAt(foot.x(), foot.y()).value_or(g);
  const double g_foot = flat ? g : foot.z();

  // Height: the far end's ray meets the vertical line through the foot (closest approach).
  LiftedObservation obs;
  obs.cls = d.cls;
  obs.confidence = d.confidence;
  obs.frame_index = frame_index;
  obs.truncated = uncut < 4;
  obs.box_px = {uL, vT, uR, vB};
  obs.edge_cut = {cut_left, cut_top, cut_right, cut_bottom};
  obs.camera = k_;
  obs.T_W_C = T_W_C;
  if (d.cls == ObstacleClass::Building) {
    Eigen::AlignedBox2d gb;
    bool all = true;
    // A cut edge is moved out by the image's size: the part outside the image may hold the base.
    const double l = cut_left ? uL - k_.width : uL, r_ = cut_right ? uR + k_.width : uR;
    const double t = cut_top ? vT - k_.height : vT, b = cut_bottom ? vB + k_.height : vB;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(l, t), Eigen::Vector2d(r_, t), Eigen::Vector2d(r_, b), Eigen::Vector2d(l, b)}) {
      const Vec3 ray = R * k_.ray(px);
      const auto corner = ray.z() > -cfg_.min_ray_depression ? std::nullopt : ground.intersect(c, ray, searchLimit(ray, 3.0 * cfg_.max_range_m));
      if (!corner) {
        all = false;
        break;
      }
      gb.extend(corner->head<2>());
    }
    if (all) obs.ground_box = gb;  // else stays empty
  }
  obs.canopy_aspect = cfg_.tree_canopy_aspect;
  const double h_default = cfg_.default_height_m[static_cast<std::size_t>(d.cls)];
  double h = h_default;
  const Vec3 ray_top = R * k_.ray(top_px);
  const double sin_from_vertical = ray_top.head<2>().norm();
  const bool top_cut = (cut_top && top_px.y() <= vT + 1e-6) || (cut_bottom && top_px.y() >= vB - 1e-6) ||
                       (cut_left && top_px.x() <= uL + 1e-6) || (cut_right && top_px.x() >= uR - 1e-6);
  if (!foot_below_camera && !top_cut && sin_from_vertical > std::sin(cfg_.min_top_ray_angle_deg * kDeg)) {
    const Vec3 e = Vec3::UnitZ();
    const Vec3 w0 = foot - c;
    const double b = e.dot(ray_top), dd = e.dot(w0), ee = ray_top.dot(w0);
    const double denom = 1.0 - b * b;
    if (denom > 1e-9) {
      const double lambda = (b * ee - dd) / denom;
      const double mu = (ee - b * dd) / denom;
      if (mu > 0.0 && lambda > 0.1 && lambda <= cfg_.max_height_m) {
        h = lambda;
        obs.height_measured = true;
      }
    }
  }
  if (tree && !obs.height_measured) r = std::min(r, 0.5 * h / cfg_.tree_canopy_aspect);

  obs.foot_W = Vec3(foot.x(), foot.y(), g_foot);
  obs.radius = r;
  obs.height = h;

  // Residuals of the projected model box against the detection (cut edges left out), plus a weak
  // prior on log(height) that only matters where the view does not determine the height.
  const double h_prior = h;
  const double r_prior = r;
  constexpr Eigen::Index kPriors = 3;
  auto residuals = [&](const Eigen::Vector4d& q, Eigen::VectorXd& res) -> bool {
    bool hidden = false;
    const auto gq = flat ? std::optional<double>(g) : ground.heightAt(q[0], q[1]);
    if (!gq) return false;
    const auto box = modelBox(d.cls, Vec3(q[0], q[1], *gq), std::exp(q[2]), std::exp(q[3]), cfg_.tree_canopy_aspect,
                              k_, T_W_C, &hidden);
    if (!box) return false;
    // A cut edge only says that the object reaches at least to the border: a one-sided residual.
    std::vector<double> r_list;
    r_list.push_back(cut_left ? std::max(0.0, box->x1 - uL) : box->x1 - uL);
    r_list.push_back(cut_right ? std::max(0.0, uR - box->x2) : box->x2 - uR);
    r_list.push_back(cut_top ? std::max(0.0, box->y1 - vT) : box->y1 - vT);
    r_list.push_back(cut_bottom ? std::max(0.0, vB - box->y2) : box->y2 - vB);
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
    const double clear = std::exp(q[3]) - 2.0 * cfg_.tree_canopy_aspect * std::exp(q[2]);
    res[res.size() - 1] =
        !tree ? 0.0
        : hidden ? cfg_.tree_clear_height_weight * (clear - cfg_.tree_clear_height_m)
                 : cfg_.tree_clear_height_weight * std::max(0.0, clear - cfg_.tree_max_clear_height_m);
    return true;
  };
  auto rmsOf = [](const Eigen::VectorXd& res) {
    const Eigen::Index n = res.size() - kPriors;
    return n > 0 ? std::sqrt(res.head(n).squaredNorm() / static_cast<double>(n)) : 0.0;
  };

  Eigen::Vector4d q(obs.foot_W.x(), obs.foot_W.y(), std::log(obs.radius), std::log(obs.height));
  Eigen::VectorXd res;
  if (!residuals(q, res)) return reject("object would extend behind the camera");
  obs.fit_rms_px = rmsOf(res);

  // Levenberg-Marquardt from q (levenberg_marquardt.hpp; 4 parameters). Returns the final cost.
  LmProblem<4> problem;
  problem.residuals = residuals;
  problem.step = [&](int j) { return j < 2 ? 1e-4 * std::max(1.0, range0) : 1e-5; };
  problem.iterations = cfg_.refine_iterations;
  auto fit = [&](Eigen::Vector4d& q_fit, Eigen::VectorXd& r_fit) { return levenbergMarquardt(problem, q_fit, r_fit); };

  if (cfg_.refine && res.size() > kPriors + 1) {
    std::vector<Eigen::Vector4d> starts{q};
    if (tree) {
      // Second start for crowns that hide their trunk: the box centre's ray meets the height of
      // a crown centre with the prior clear height under it.
      const Vec3 ray_c = R * k_.ray(ctr);
      const double zc = g_foot + cfg_.tree_clear_height_m + cfg_.tree_canopy_aspect * r;
      if (ray_c.z() < -1e-6 && c.z() > zc) {
        const Vec3 pc = c + (zc - c.z()) / ray_c.z() * ray_c;
        const double depth_c = (R.transpose() * (pc - c)).z();
        const double rc = std::max(cfg_.min_radius_m, 0.5 * (uR - uL) * depth_c / k_.fx);
        starts.emplace_back(pc.x(), pc.y(), std::log(rc),
                            std::log(cfg_.tree_clear_height_m + 2.0 * cfg_.tree_canopy_aspect * rc));
      }
    }
    double best_cost = 1e300;
    Eigen::Vector4d best_q = q;
    Eigen::VectorXd best_res = res;
    for (const auto& s0 : starts) {
      Eigen::Vector4d qs = s0;
      Eigen::VectorXd rs;
      if (!residuals(qs, rs) || rs.size() != res.size()) continue;
      const double cost = fit(qs, rs);
      if (cost < best_cost) {
        best_cost = cost;
        best_q = qs;
        best_res = rs;
      }
    }
    const double rms = rmsOf(best_res);
    const double range_fit = (Eigen::Vector2d(best_q[0], best_q[1]) - c.head<2>()).norm();
    const auto g_fit = flat ? std::optional<double>(g) : ground.heightAt(best_q[0], best_q[1]);
    if (g_fit && rms <= cfg_.refine_max_rms_px && range_fit <= cfg_.max_range_m && std::exp(best_q[3]) <= cfg_.max_height_m) {
      obs.foot_W = Vec3(best_q[0], best_q[1], *g_fit);
      obs.radius = std::max(cfg_.min_radius_m, std::exp(best_q[2]));
      obs.height = std::exp(best_q[3]);
      obs.fit_rms_px = rms;
    }
  }
  // The far end outside the image: the object reaches at least to the border, and may well be
  // as tall as its class usually is (err on the safe side).
  if (top_cut) obs.height = std::max(obs.height, h_default);
  obs.range_m = (obs.foot_W - c).head<2>().norm();
  obs.camera_W = c;
  return LiftResult{obs, {}};
}

}  // namespace gapf::mapping
