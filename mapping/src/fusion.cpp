#include "gapf/mapping/fusion.hpp"

#include "gapf/common/log.hpp"
#include "gapf/mapping/params.hpp"

#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <tuple>

namespace gapf::mapping {

// Every declared range (params.cpp); a misuse is an InputError naming the key.
ObstacleFuser::ObstacleFuser(FusionConfig cfg, std::shared_ptr<const Terrain> terrain)
    : cfg_(std::move(cfg)), terrain_(std::move(terrain)) {
  if (terrain_ && terrain_->isFlat()) terrain_.reset();  // the tracks' own foot heights are that plane
  checkParams(cfg_, "fusion");
}

double ObstacleFuser::Track::height() const {
  // Heights measured by the view win over class defaults (nadir views), which only fill in.
  return w_h_measured > 0.0 ? sum_h_measured / w_h_measured : sum_h_default / w_h_default;
}

bool ObstacleFuser::nearNadir(const LiftedObservation& o) const {
  return o.camera.width > 0 && -o.T_W_C.linear().col(2).z() >= std::cos(cfg_.parallax.max_off_nadir_deg * M_PI / 180.0);
}

namespace {

// Per observation of a frame: the largest other building box of the frame holding at least
// `share` of its image box's area (a facade or a roof section the detector boxed besides the
// whole building), else -1. Near nadir only (`near_nadir`): there a box inside another's is a
// footprint inside the other's, which that building's box covers; in an oblique view it may be a
// building in front of a taller one.
std::vector<int> containingBuildingBox(const std::vector<LiftedObservation>& frame, double share,
                                       const std::function<bool(const LiftedObservation&)>& near_nadir) {
  std::vector<int> out(frame.size(), -1);
  if (!(share > 0.0)) return out;
  auto area = [](const std::array<double, 4>& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); };
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto& a = frame[i].box_px;
    if (frame[i].cls != ObstacleClass::Building || !(area(a) > 0.0) || !near_nadir(frame[i])) continue;
    double best = 0.0;
    for (std::size_t j = 0; j < frame.size(); ++j) {
      const auto& b = frame[j].box_px;
      if (j == i || frame[j].cls != ObstacleClass::Building || !(area(b) > area(a)) || !near_nadir(frame[j])) continue;
      const double inter = std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0])) * std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
      if (inter >= share * area(a) && area(b) > best) best = area(b), out[i] = static_cast<int>(j);
    }
  }
  return out;
}

}  // namespace

void ObstacleFuser::addFrame(const std::vector<LiftedObservation>& frame) {
  // Candidate pairs inside the gate, matched greedily nearest first, one observation per track
  // and frame (two detections in one frame are two objects). A building box inside a larger one
  // of the frame comes after all others: it must not take the track of the building it is part of.
  const std::vector<int> container =
      containingBuildingBox(frame, cfg_.part_box_share, [this](const LiftedObservation& o) { return nearNadir(o); });
  std::vector<std::tuple<bool, double, std::size_t, std::size_t>> pairs;  // inside another, distance, obs, track
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto& o = frame[i];
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const Track& tr = tracks_[t];
      if (tr.cls != o.cls) continue;
      // A track of part boxes only (a facade) takes no box of the whole building (a ground box
      // holding the track's and larger), even when that view's poor nadir foot lies nearer: it
      // belongs to the building's own track, or starts one. A box like the parts' may join.
      if (container[i] < 0 && std::all_of(tr.part_of.begin(), tr.part_of.end(), [](int u) { return u >= 0; }) && !tr.ground_box.isEmpty() &&
          !o.ground_box.isEmpty()) {
        const auto both = tr.ground_box.intersection(o.ground_box);
        if (!both.isEmpty() && both.volume() >= cfg_.part_box_share * tr.ground_box.volume() &&
            cfg_.part_box_share * o.ground_box.volume() > tr.ground_box.volume())
          continue;
      }
      const double dist = (tr.mean() - o.foot_W.head<2>()).norm();
      const double gate = cfg_.gate_base_m + cfg_.gate_size_factor * (tr.radius() + o.radius) +
                          cfg_.gate_range_factor * o.range_m;
      // A building seen near nadir (where one view's foot and size are poor): the base lies in
      // every view's ground box, so an overlap with the track's intersection of them joins it.
      const bool ground_overlap = cfg_.parallax.enabled && nearNadir(o) && !tr.ground_box.isEmpty() && !o.ground_box.isEmpty() &&
                                  !tr.ground_box.intersection(o.ground_box).isEmpty();
      if (dist < gate || ground_overlap) pairs.emplace_back(container[i] >= 0, dist, i, t);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> assigned(frame.size(), -1);
  std::vector<bool> used(tracks_.size(), false);
  for (const auto& [inside, dist, i, t] : pairs) {
    if (assigned[i] >= 0 || used[t]) continue;
    assigned[i] = static_cast<int>(t);
    used[t] = true;
  }
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto& o = frame[i];
    if (!(o.confidence > 0.0) || !o.foot_W.allFinite() || !(o.radius > 0.0) || !(o.height > 0.0))
      throw std::invalid_argument("fusion: malformed observation (confidence, position or size)");
    if (assigned[i] < 0) {
      Track fresh;
      fresh.cls = o.cls;
      fresh.first_frame = o.frame_index;
      fresh.canopy_aspect = o.canopy_aspect;
      tracks_.push_back(std::move(fresh));
      assigned[i] = static_cast<int>(tracks_.size() - 1);
    }
    Track& tr = tracks_[static_cast<std::size_t>(assigned[i])];
    // Confidence-weighted running means (README, "Fusion").
    // Lifting errors grow with range (a pixel covers more ground): nearer views weigh more.
    const double range_factor = cfg_.range_scale_m > 0.0 ? 1.0 / (1.0 + std::pow(o.range_m / cfg_.range_scale_m, 2)) : 1.0;
    const double w = o.confidence * (o.truncated ? cfg_.truncated_weight : 1.0) * range_factor;
    const Eigen::Vector2d xy = o.foot_W.head<2>();
    tr.w += w;
    tr.sum_xy += w * xy;
    tr.sum_xx += w * xy.squaredNorm();
    tr.sum_r += w * o.radius;
    tr.sum_z += w * o.foot_W.z();
    if (o.height_measured) {
      tr.w_h_measured += w;
      tr.sum_h_measured += w * o.height;
    } else {
      tr.w_h_default += w;
      tr.sum_h_default += w * o.height;
    }
    if (o.cls == ObstacleClass::Building && nearNadir(o) && !o.ground_box.isEmpty()) {
      // A view that joined by its foot but whose ground box misses the track's (a poor box) does
      // not empty it.
      if (tr.ground_box.isEmpty()) tr.ground_box = o.ground_box;
      else if (const auto both = tr.ground_box.intersection(o.ground_box); !both.isEmpty()) tr.ground_box = both;
    }
    tr.confidences.push_back(o.confidence);
    tr.members.push_back(o);
    tr.weights.push_back(w);
    tr.part_of.push_back(-1);
    tr.last_frame = o.frame_index;
  }
  // Each track took at most one observation of this frame, its last member.
  for (std::size_t i = 0; i < frame.size(); ++i)
    if (container[i] >= 0 && assigned[static_cast<std::size_t>(container[i])] != assigned[i])
      tracks_[static_cast<std::size_t>(assigned[i])].part_of.back() = assigned[static_cast<std::size_t>(container[i])];
}

ObstacleUncertainty ObstacleFuser::uncertaintyOf(const Track& tr, const std::vector<bool>& keep,
                                                 const LiftedObservation& fused, const UncertaintyModel& u) {
  // README, "Uncertainty". Horizontal: pose noise moves all feet of a view together, and real GPS
  // and compass errors drift slowly, so their share is NOT averaged down over the views (the
  // weighted mean of the per-view covariances). The views' own scatter is averaged (standard
  // error of the weighted mean), plus a per-view lifting floor that one or two views cannot show.
  const double sg2 = u.pose.gps_sigma_m * u.pose.gps_sigma_m;
  const double sh = u.pose.heading_sigma_deg * M_PI / 180.0;
  Eigen::Matrix2d pose = Eigen::Matrix2d::Zero(), scatter = Eigen::Matrix2d::Zero();
  double w_sum = 0, w2_sum = 0, lift = 0, zrel = 0, h_var = 0, w_h = 0;
  const Eigen::Vector2d mean = fused.foot_W.head<2>();
  for (std::size_t i = 0; i < tr.members.size(); ++i) {
    if (!keep[i]) continue;
    const auto& m = tr.members[i];
    const double w = tr.weights[i];
    const Eigen::Vector2d d = (m.foot_W - m.camera_W).head<2>();  // camera -> foot, horizontal
    const Eigen::Vector2d d_perp(-d.y(), d.x());                  // a heading error turns d
    const double cam_agl = std::max(1.0, m.camera_W.z() - m.foot_W.z());
    const double s_rel = u.pose.altitude_sigma_m / cam_agl;       // a height error scales d
    pose += w * (sg2 * Eigen::Matrix2d::Identity() + sh * sh * d_perp * d_perp.transpose() +
                 s_rel * s_rel * d * d.transpose());
    const Eigen::Vector2d e = m.foot_W.head<2>() - mean;
    scatter += w * e * e.transpose();
    const double sl = u.lift_sigma_m + u.lift_sigma_per_m * m.range_m;
    lift += w * sl * sl;
    zrel += w * s_rel * s_rel;
    if (m.height_measured == fused.height_measured) {
      h_var += w * (m.height - fused.height) * (m.height - fused.height);
      w_h += w;
    }
    w_sum += w;
    w2_sum += w * w;
  }
  const double n_eff = w_sum * w_sum / w2_sum;  // effective number of views
  ObstacleUncertainty out;
  out.foot_z_m = fused.foot_W.z();
  out.position_cov_m2 = pose / w_sum + scatter / w_sum / n_eff + (lift / w_sum) * Eigen::Matrix2d::Identity();
  out.sigma_h_m = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(out.position_cov_m2).eigenvalues().maxCoeff()));
  // Vertical: the scatter of the heights (standard error), and the altitude error, which scales
  // the whole view and hence the height.
  const double h = fused.height;
  out.sigma_v_m = std::sqrt((w_h > 0 ? h_var / w_h / n_eff : 0.0) + h * h * zrel / w_sum);
  const auto c = static_cast<std::size_t>(tr.cls);
  if (fused.height_measured) {
    out.height_lower_m = std::max(0.1, h - u.top_below_m[c] - u.interval_sigmas * out.sigma_v_m);
    out.height_upper_m = h + u.top_above_m[c] + u.interval_sigmas * out.sigma_v_m;
  } else {
    out.height_lower_m = std::min(h, u.default_height_lower_m[c]);
    out.height_upper_m = std::max(h, u.default_height_upper_m[c]);
  }
  return out;
}

namespace {

// An edge is used when the lifter did not find it cut and it keeps `border_px` from the image
// border (a detector's box at the border ends a few pixels inside it).
bool edgeUsable(const LiftedObservation& v, int e, double border_px) {
  if (v.edge_cut[static_cast<std::size_t>(e)]) return false;
  const double x = v.box_px[static_cast<std::size_t>(e)];
  const double limit = (e == 0 || e == 2) ? v.camera.width : v.camera.height;
  return x > border_px && x < limit - border_px;
}

struct ParallaxBox {
  Vec3 centre_W;  // of the footprint, at its bottom
  double hx, hy, h;  // h: the top (a gable's ridge) above the bottom
  double roof;       // a gable's rise from the eaves to the ridge (0: a flat roof)
  double sigma_h;
  double rms_px;         // over the inlier edges
  double outlier_share;  // edges off by more than 3 robust scales / all edges
  double cost;           // the robust cost the fit minimised
  int views;
};

// Over terrain (not flat) the building stands on the lowest ground under its footprint.
double boxBottom(const Terrain* terrain, double ground_z, double x, double y, double hx, double hy) {
  if (!terrain) return ground_z;
  return lowestGroundUnder(*terrain, Eigen::Vector2d(x - hx, y - hy), Eigen::Vector2d(x + hx, y + hy), 3).value_or(ground_z);
}

// The image box of an axis-aligned building: walls of half-widths (hx, hy) up to the eaves at
// `eave` above `bottom`, and, when `roof` > 0, a gable ridge `roof` higher along the longer side
// (its two ends are the only points above the eaves). roof = 0 is the flat box of projectedBox.
// The box is that of the building's outline inside the image, as a detector boxes what it sees:
// where the outline crosses the image border, the box of the whole outline would reach further
// along the border than the part in view (a tall building at the border leans out of the image),
// and the fit would take that difference for height. The outline is the convex hull of the
// projected corners (the building is convex), clipped to the image rectangle.
std::optional<PixelBox> buildingBox(const Vec3& c, double bottom, double hx, double hy, double eave, double roof, const CameraIntrinsics& k,
                                    const Transform& T_W_C) {
  const Transform T_C_W = T_W_C.inverse();
  std::vector<Eigen::Vector2d> pts;
  auto add = [&](const Vec3& p) {
    const auto px = k.project(T_C_W * p);
    if (!px) return false;
    pts.push_back(*px);
    return true;
  };
  for (int i = 0; i < 8; ++i) {
    const Vec3 p(c.x() + ((i & 1) ? hx : -hx), c.y() + ((i & 2) ? hy : -hy), bottom + ((i & 4) ? eave : 0.0));
    if (!add(p)) return std::nullopt;
  }
  if (roof > 0.0) {
    const Vec3 half = hx >= hy ? Vec3(hx, 0, 0) : Vec3(0, hy, 0);
    const Vec3 mid(c.x(), c.y(), bottom + eave + roof);
    if (!add(mid + half) || !add(mid - half)) return std::nullopt;
  }
  auto boxOf = [](const std::vector<Eigen::Vector2d>& q) {
    PixelBox b{1e300, 1e300, -1e300, -1e300};
    for (const auto& p : q) {
      b.x1 = std::min(b.x1, p.x()), b.x2 = std::max(b.x2, p.x());
      b.y1 = std::min(b.y1, p.y()), b.y2 = std::max(b.y2, p.y());
    }
    return b;
  };
  const PixelBox whole = boxOf(pts);
  const double w = k.width, h = k.height;
  if (!(w > 0 && h > 0) || (whole.x1 >= 0.0 && whole.y1 >= 0.0 && whole.x2 <= w && whole.y2 <= h)) return whole;
  // The hull's order from OpenCV (its points in float; the clip below in double, since the fit
  // differentiates the box numerically with steps of a thousandth of a pixel).
  std::vector<cv::Point2f> f;
  for (const auto& p : pts) f.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  std::vector<int> order;
  cv::convexHull(f, order, false, false);
  std::vector<Eigen::Vector2d> poly;
  for (int i : order) poly.push_back(pts[static_cast<std::size_t>(i)]);
  // Sutherland-Hodgman against the four borders: keep side(p) >= 0.
  auto clip = [&](auto side) {  // a template, not std::function: the fit calls this per residual
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& a = poly[i];
      const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
      const double sa = side(a), sb = side(b);
      if (sa >= 0.0) out.push_back(a);
      if ((sa >= 0.0) != (sb >= 0.0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
    }
    poly = std::move(out);
  };
  clip([](const Eigen::Vector2d& p) { return p.x(); });
  clip([w](const Eigen::Vector2d& p) { return w - p.x(); });
  clip([](const Eigen::Vector2d& p) { return p.y(); });
  clip([h](const Eigen::Vector2d& p) { return h - p.y(); });
  return poly.empty() ? whole : boxOf(poly);  // out of view: the whole box, which no box matches
}

// The building (x, y, hx, hy, eave height, gable rise) whose projected image boxes best match the
// views' (uncut edges only), by Levenberg-Marquardt with a numerical Jacobian, standing on
// `ground_z` (or on the terrain). A gable's image box reaches the ridge only along the ridge and
// the eaves across it, so a flat box of one height fits it between the two, low. The residuals
// go through a Cauchy loss rho(r) = c^2 log(1 + (r / c)^2) (c = robust_scale_px), minimised as
// iteratively reweighted least squares (weights 1 / (1 + (r / c)^2) in the normal equations, a
// step kept when the robust cost falls): a detector's box edge that took in the building's cast
// shadow or a neighbour lies tens of pixels out, in every view from one side, and would pull a
// least-squares fit into a wrong footprint and height. The height's sigma comes from the inlier
// edges' residual variance and their (J^T J)^-1. std::nullopt when the views do not determine it.
// A starting footprint of the fit: centre and half-widths on the ground.
struct Footprint {
  double x, y, hx, hy;
};

std::optional<ParallaxBox> fitBoxOverViews(const std::vector<const LiftedObservation*>& views, const Footprint& start,
                                           double ground_z, double h_start, double roof_start, const ParallaxConfig& cfg,
                                           const Terrain* terrain) {
  constexpr int kP = 6;
  using V = Eigen::Matrix<double, kP, 1>;
  using M = Eigen::Matrix<double, kP, kP>;
  auto residuals = [&](const V& t, Eigen::VectorXd& r) -> bool {
    std::vector<double> out;
    const double bottom = boxBottom(terrain, ground_z, t[0], t[1], t[2], t[3]);
    for (const LiftedObservation* v : views) {
      const auto b = buildingBox(Vec3(t[0], t[1], 0.0), bottom, t[2], t[3], t[4], t[5], v->camera, v->T_W_C);
      if (!b) return false;
      const double pred[4] = {b->x1, b->y1, b->x2, b->y2};
      for (int e = 0; e < 4; ++e)
        if (edgeUsable(*v, e, cfg.border_px)) out.push_back(pred[e] - v->box_px[static_cast<std::size_t>(e)]);
    }
    r = Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
    return true;
  };
  auto clampParams = [](V& t) {
    t[2] = std::max(0.5, t[2]);
    t[3] = std::max(0.5, t[3]);
    t[4] = std::clamp(t[4], 0.5, 150.0);
    t[5] = std::clamp(t[5], 0.0, 150.0);
  };
  V t;
  const double h0 = std::max(2.0, h_start);
  t << start.x, start.y, std::max(1.0, start.hx), std::max(1.0, start.hy), h0 - roof_start, roof_start;
  clampParams(t);
  Eigen::VectorXd r;
  if (!residuals(t, r) || r.size() < kP + 2) return std::nullopt;
  const double c2 = cfg.robust_scale_px * cfg.robust_scale_px;
  auto robustCost = [&](const Eigen::VectorXd& res) { return c2 * (res.array().square() / c2).log1p().sum(); };
  auto weights = [&](const Eigen::VectorXd& res) -> Eigen::VectorXd { return (1.0 + res.array().square() / c2).inverse().matrix(); };
  double cost = robustCost(r), lambda = 1e-3;
  Eigen::MatrixXd J(r.size(), kP);
  auto jacobian = [&]() {
    for (int j = 0; j < kP; ++j) {
      V tj = t;
      const double step = 1e-4 * std::max(1.0, std::abs(t[j]));
      tj[j] += step;  // forward: the gable's rise is one-sided at 0
      Eigen::VectorXd rj;
      if (!residuals(tj, rj) || rj.size() != r.size()) return false;
      J.col(j) = (rj - r) / step;
    }
    return true;
  };
  for (int it = 0; it < cfg.iterations; ++it) {
    if (!jacobian()) return std::nullopt;
    const Eigen::VectorXd w = weights(r);
    const M A = J.transpose() * w.asDiagonal() * J;
    const V g = J.transpose() * w.cwiseProduct(r);
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      M Ad = A;
      Ad.diagonal() += lambda * A.diagonal().cwiseMax(1e-9);
      V next = t - Ad.ldlt().solve(g);
      clampParams(next);
      Eigen::VectorXd rn;
      if (next.allFinite() && residuals(next, rn) && rn.size() == r.size() && robustCost(rn) < cost) {
        const double gain = cost - robustCost(rn);
        t = next, r = rn, cost = robustCost(rn);
        lambda = std::max(1e-9, lambda * 0.3);
        improved = true;
        if (gain < 1e-10 * (1.0 + cost)) it = cfg.iterations;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  // A footprint under 3 m across is not a building's (a shed keeps its views' estimate): the fit
  // squeezed a side that no view showed whole (a piece of a larger building's views).
  if (t[2] < 1.5 || t[3] < 1.5) return std::nullopt;
  if (!jacobian()) return std::nullopt;  // at the solution, for the covariance
  // The inliers (within 3 scales, where the Cauchy weight exceeds 0.1) are a least-squares fit:
  // their variance and Jacobian give the covariance.
  std::vector<Eigen::Index> inliers;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (std::abs(r[i]) <= 3.0 * cfg.robust_scale_px) inliers.push_back(i);
  const auto n = static_cast<Eigen::Index>(inliers.size());
  // A flat roof (no rise) leaves the rise's column empty: the covariance is that of the flat box.
  const int np = t[5] > 1e-3 ? kP : kP - 1;
  if (n <= np) return std::nullopt;
  Eigen::MatrixXd Jp(n, np);
  double ss = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    Jp.row(k) = J.row(inliers[static_cast<std::size_t>(k)]).leftCols(np);
    ss += r[inliers[static_cast<std::size_t>(k)]] * r[inliers[static_cast<std::size_t>(k)]];
  }
  const double var = ss / static_cast<double>(n - np);
  const Eigen::MatrixXd JtJ = Jp.transpose() * Jp;
  // A side of the footprint that no view showed (its edges cut in every view) leaves a direction
  // of (centre, half-width) undetermined: the height still is when that direction does not move
  // it. The covariance is then the pseudo-inverse over the determined directions.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(JtJ);
  const double lmax = eig.eigenvalues().maxCoeff();
  if (!(lmax > 0.0)) return std::nullopt;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(np, np);
  std::vector<bool> undetermined(static_cast<std::size_t>(np), false);
  for (int i = 0; i < np; ++i) {
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    if (eig.eigenvalues()[i] > 1e-9 * lmax) {
      cov += var / eig.eigenvalues()[i] * v * v.transpose();
      continue;
    }
    if (std::abs(v[4]) > 0.05 || (np == kP && std::abs(v[5]) > 0.05)) return std::nullopt;  // the height is not determined
    for (int j = 0; j < np; ++j) undetermined[static_cast<std::size_t>(j)] = undetermined[static_cast<std::size_t>(j)] || std::abs(v[j]) > 0.05;
  }
  // The top is eave + rise: its variance sums theirs and their covariance.
  const double var_h = np == kP ? cov(4, 4) + cov(5, 5) + 2.0 * cov(4, 5) : cov(4, 4);
  if (!(var_h >= 0.0)) return std::nullopt;
  // A determined half-width must be so within half of it (plus 0.5 m): else it was fitted into a
  // side that the views barely show.
  for (int j : {2, 3})
    if (!undetermined[static_cast<std::size_t>(j)] && !(std::sqrt(std::max(0.0, cov(j, j))) <= 0.5 * t[j] + 0.5)) return std::nullopt;
  ParallaxBox out;
  out.centre_W = Vec3(t[0], t[1], boxBottom(terrain, ground_z, t[0], t[1], t[2], t[3]));
  out.hx = t[2], out.hy = t[3], out.h = t[4] + t[5], out.roof = t[5];
  out.sigma_h = std::sqrt(var_h);
  out.rms_px = std::sqrt(ss / static_cast<double>(n));
  out.outlier_share = 1.0 - static_cast<double>(n) / static_cast<double>(r.size());
  out.cost = cost;
  out.views = static_cast<int>(views.size());
  return out;
}

// Per view (debug log): the frame, its box and each edge's residual under the fit ('-': left out).
void logViewResiduals(const std::vector<const LiftedObservation*>& views, const ParallaxBox& p, double border_px) {
  for (const LiftedObservation* v : views) {
    const auto b = buildingBox(p.centre_W, p.centre_W.z(), p.hx, p.hy, p.h - p.roof, p.roof, v->camera, v->T_W_C);
    if (!b) continue;
    const double pred[4] = {b->x1, b->y1, b->x2, b->y2};
    std::string res;
    for (int e = 0; e < 4; ++e)
      res += edgeUsable(*v, e, border_px) ? fmt::format(" {:+.1f}", pred[e] - v->box_px[static_cast<std::size_t>(e)]) : std::string(" -");
    log::debug("  frame {}: box ({:.0f}, {:.0f}, {:.0f}, {:.0f}), predicted - box:{}", v->frame_index, v->box_px[0], v->box_px[1],
               v->box_px[2], v->box_px[3], res);
  }
}

// The fit from several starting heights, roof shapes and footprints (the box's height and size
// trade off in each view, and the robust loss has a valley for every subset of edges it can call
// outliers): the one of least robust cost. Footprints: the track's fused one (a square of its
// radius), and three from the views' ground boxes (the ground under each box's corners: a side
// lies at the building's base where it is the box's near edge, further out where the roof leans
// over it): their intersection (each side's innermost; seen from both sides, the footprint, but a
// box the detector cut short pulls it in), their per-side median, and their union (outermost). A
// view of a neighbour associated to the track is four outlier edges to the robust loss.
std::optional<ParallaxBox> robustBoxFit(const std::vector<const LiftedObservation*>& views, const gapf::Obstacle& start, double ground_z,
                                        double h_views, const ParallaxConfig& cfg, const Terrain* terrain) {
  const double half0 = start.shape == gapf::Shape::Box ? std::max(start.half_extents.x(), start.half_extents.y()) : start.radius;
  std::vector<Footprint> footprints{{start.p_W.x(), start.p_W.y(), half0, half0}};
  std::array<std::vector<double>, 4> sides;  // x min, y min, x max, y max
  for (const LiftedObservation* v : views) {
    if (v->ground_box.isEmpty()) continue;
    for (int k = 0; k < 2; ++k) {
      sides[static_cast<std::size_t>(k)].push_back(v->ground_box.min()[k]);
      sides[static_cast<std::size_t>(k + 2)].push_back(v->ground_box.max()[k]);
    }
  }
  if (!sides[0].empty()) {
    for (auto& sd : sides) std::sort(sd.begin(), sd.end());
    const std::size_t n = sides[0].size();
    auto footprint = [](double x1, double y1, double x2, double y2) { return Footprint{0.5 * (x1 + x2), 0.5 * (y1 + y2), 0.5 * (x2 - x1), 0.5 * (y2 - y1)}; };
    const Footprint inner = footprint(sides[0][n - 1], sides[1][n - 1], sides[2][0], sides[3][0]);
    if (inner.hx > 0.0 && inner.hy > 0.0) footprints.push_back(inner);
    footprints.push_back(footprint(sides[0][n / 2], sides[1][n / 2], sides[2][(n - 1) / 2], sides[3][(n - 1) / 2]));
    footprints.push_back(footprint(sides[0][0], sides[1][0], sides[2][n - 1], sides[3][n - 1]));
  }
  std::optional<ParallaxBox> b;
  for (const Footprint& fp : footprints)
    for (double h0 : {h_views, 6.0, 15.0, 30.0, 45.0})
      for (double roof_share : {0.0, 0.25}) {  // a flat roof and a gable
        const auto p = fitBoxOverViews(views, fp, ground_z, h0, roof_share * h0, cfg, terrain);
        if (p && (!b || p->cost < b->cost)) b = p;
      }
  return b;
}

// The gates a fit must pass to set the building's box.
bool acceptable(const ParallaxBox& p, const ParallaxConfig& cfg) {
  return p.rms_px <= cfg.max_rms_px && p.sigma_h <= cfg.max_relative_sigma * p.h && p.outlier_share <= cfg.max_outlier_share;
}

// One track's fused obstacle and, for buildings, its parallax fit (README "Fusion").
struct TrackFusion {
  FusedObstacle f;
  std::vector<LiftedObservation> views;  // what the parallax fit used: one view per frame
  bool fit_tried = false;
  std::optional<ParallaxBox> fit;  // the least-cost fit, accepted or not
  bool fitted = false;             // the fit passed the gates and set the box
};

double boxArea(const std::array<double, 4>& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); }

// The share of box a's area inside box b (x1, y1, x2, y2).
double shareInside(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double area = boxArea(a);
  if (!(area > 0.0)) return 0.0;
  return boxArea({std::max(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]), std::min(a[3], b[3])}) / area;
}

// Fitted footprints on the ground: the area both cover over the smaller one's.
double footprintOverlap(const ParallaxBox& a, const ParallaxBox& b) {
  auto rect = [](const ParallaxBox& p) {
    return std::array<double, 4>{p.centre_W.x() - p.hx, p.centre_W.y() - p.hy, p.centre_W.x() + p.hx, p.centre_W.y() + p.hy};
  };
  const auto ra = rect(a), rb = rect(b);
  return std::max(shareInside(ra, rb), shareInside(rb, ra));
}

}  // namespace

std::vector<FusedObstacle> ObstacleFuser::obstacles() const {
  auto kept = [&](const Track& tr) { return static_cast<int>(tr.confidences.size()) >= cfg_.min_observations; };
  // Everything but the id, from one track's members. `every_view`: no member is left out as an
  // outlying foot (a merged building's tracks were apart by their feet).
  auto fuseTrack = [&](const Track& tr, bool every_view = false) {
    TrackFusion out;
    const int n = static_cast<int>(tr.confidences.size());
    // Fused confidence: the mean of the k highest. One lucky frame does not make an object
    // certain, and a few poor frames (motion blur, edge of the image) do not make it doubtful.
    std::vector<double> c = tr.confidences;
    const std::size_t k = std::min<std::size_t>(c.size(), static_cast<std::size_t>(cfg_.confidence_top_k));
    std::partial_sort(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(k), c.end(), std::greater<>());
    double conf = 0.0;
    for (std::size_t i = 0; i < k; ++i) conf += c[i];
    conf /= static_cast<double>(k);

    LiftedObservation fused;
    fused.cls = tr.cls;
    fused.confidence = conf;
    fused.canopy_aspect = tr.canopy_aspect;
    // Robust final estimate: the weighted mean over the members near the weighted median foot.
    std::vector<bool> keep(tr.members.size(), true);
    if (tr.members.size() >= 4 && !every_view) {
      auto weightedMedian = [&](const std::vector<double>& v) {
        std::vector<std::size_t> idx(v.size());
        for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
        std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
        double total = 0, acc = 0;
        for (double wi : tr.weights) total += wi;
        for (std::size_t i : idx) {
          acc += tr.weights[i];
          if (acc >= 0.5 * total) return v[i];
        }
        return v[idx.back()];
      };
      std::vector<double> xs, ys;
      for (const auto& m : tr.members) {
        xs.push_back(m.foot_W.x());
        ys.push_back(m.foot_W.y());
      }
      const Eigen::Vector2d med(weightedMedian(xs), weightedMedian(ys));
      std::vector<double> dist;
      for (const auto& m : tr.members) dist.push_back((m.foot_W.head<2>() - med).norm());
      std::vector<double> sorted = dist;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
      const double mad = sorted[sorted.size() / 2];
      const double limit = std::max(cfg_.outlier_mads * mad, cfg_.outlier_floor_m);
      for (std::size_t i = 0; i < dist.size(); ++i) keep[i] = dist[i] <= limit;
    }
    double w_sum = 0, z_sum = 0, r_sum = 0, wm = 0, hm = 0, wd = 0, hd = 0, xx = 0;
    Eigen::Vector2d xy_sum(0, 0);
    for (std::size_t i = 0; i < tr.members.size(); ++i) {
      if (!keep[i]) continue;
      const auto& m = tr.members[i];
      const double wi = tr.weights[i];
      w_sum += wi;
      xy_sum += wi * m.foot_W.head<2>();
      xx += wi * m.foot_W.head<2>().squaredNorm();
      z_sum += wi * m.foot_W.z();
      r_sum += wi * m.radius;
      (m.height_measured ? wm : wd) += wi;
      (m.height_measured ? hm : hd) += wi * m.height;
    }
    const Eigen::Vector2d mean = xy_sum / w_sum;
    fused.foot_W = Vec3(mean.x(), mean.y(), z_sum / w_sum);
    fused.radius = r_sum / w_sum;
    // Heights measured by the view win over class defaults (nadir views), which only fill in.
    fused.height = wm > 0.0 ? hm / wm : hd / wd;
    fused.height_measured = wm > 0.0;

    FusedObstacle& f = out.f;
    f.obstacle = fused.toObstacle("");
    f.threat_distance = threatDistance(tr.cls, conf, cfg_.threat);  // Eq. 7
    f.observations = n;
    f.first_frame = tr.first_frame;
    f.last_frame = tr.last_frame;
    f.position_spread_m = std::sqrt(std::max(0.0, xx / w_sum - mean.squaredNorm()));
    f.height_measured = fused.height_measured;
    f.height_source = fused.height_measured ? "oblique views" : "class default";
    f.uncertainty = uncertaintyOf(tr, keep, fused, cfg_.uncertainty);
    if (tr.cls == ObstacleClass::Building && cfg_.parallax.enabled) {
      // Heights from parallax: near-nadir views from positions far enough apart. One view per
      // frame: a track merged from several (one building's tracks) can hold two boxes of one
      // frame, the detector's boxes of two parts of the building or of the whole and a part, and
      // their union is the building's box in that frame (each edge from the box that reaches
      // furthest, cut as that box's edge was). Apart, a part's inner edge is an outlier to the
      // fit, but its other edges, short of the building's by a few pixels where the detector
      // split it, are not, and pull the fit.
      bool near_nadir = true;
      double baseline = 0.0, above = 0.0;
      std::vector<LiftedObservation>& views = out.views;
      for (std::size_t i = 0; i < tr.members.size(); ++i) {
        if (!keep[i]) continue;
        const LiftedObservation& m = tr.members[i];
        near_nadir = near_nadir && nearNadir(m);
        if (m.camera.width <= 0) continue;
        auto same = std::find_if(views.begin(), views.end(), [&](const LiftedObservation& v) { return v.frame_index == m.frame_index; });
        if (same != views.end()) {
          for (int e = 0; e < 4; ++e) {
            const auto q = static_cast<std::size_t>(e);
            if (e < 2 ? m.box_px[q] < same->box_px[q] : m.box_px[q] > same->box_px[q]) same->box_px[q] = m.box_px[q], same->edge_cut[q] = m.edge_cut[q];
          }
          continue;
        }
        for (const auto& v : views) baseline = std::max(baseline, (v.camera_W - m.camera_W).head<2>().norm());
        above += m.camera_W.z() - fused.foot_W.z();
        views.push_back(m);
      }
      if (!views.empty()) above /= static_cast<double>(views.size());
      if (near_nadir && static_cast<int>(views.size()) >= cfg_.parallax.min_views && above > 0.0 &&
          baseline >= cfg_.parallax.min_baseline_ratio * above) {
        out.fit_tried = true;
        std::vector<const LiftedObservation*> view_ptrs;
        for (const auto& v : views) view_ptrs.push_back(&v);
        out.fit = robustBoxFit(view_ptrs, f.obstacle, fused.foot_W.z(), fused.height, cfg_.parallax, terrain_.get());
        if (out.fit && acceptable(*out.fit, cfg_.parallax)) {
          const ParallaxBox& p = *out.fit;
          out.fitted = true;
          f.obstacle.shape = gapf::Shape::Box;
          f.obstacle.p_W = Vec3(p.centre_W.x(), p.centre_W.y(), p.centre_W.z() + 0.5 * p.h);
          f.obstacle.half_extents = Vec3(p.hx, p.hy, 0.5 * p.h);
          f.height_measured = true;
          f.height_source = "parallax";
          const auto ci = static_cast<std::size_t>(tr.cls);
          const UncertaintyModel& u = cfg_.uncertainty;
          f.uncertainty.sigma_v_m = p.sigma_h;
          f.uncertainty.foot_z_m = p.centre_W.z();  // the height is above the box's bottom
          f.uncertainty.height_lower_m = std::max(0.1, p.h - u.top_below_m[ci] - u.interval_sigmas * p.sigma_h);
          // The box edges of near-nadir views show the building's outline, not what stands inside
          // it (roof units, stair houses): the interval's top allows for them.
          f.uncertainty.height_upper_m = p.h + std::max(u.top_above_m[ci], cfg_.parallax.roof_units_m) + u.interval_sigmas * p.sigma_h;
        }
      }
    }
    return out;
  };

  std::vector<Track> tracks;
  for (const Track& tr : tracks_) {
    if (!kept(tr)) continue;
    // A track whose every box lay inside a larger building box of a kept track in the same frame
    // is a part of that building (its facade, a roof section): no view showed it apart.
    if (tr.cls == ObstacleClass::Building &&
        std::all_of(tr.part_of.begin(), tr.part_of.end(), [&](int u) { return u >= 0 && kept(tracks_[static_cast<std::size_t>(u)]); })) {
      log::debug("fusion: a track of {} building boxes left out: each lay inside a larger building box of its frame", tr.confidences.size());
      continue;
    }
    tracks.push_back(tr);
  }
  std::vector<TrackFusion> fusions;
  for (const Track& tr : tracks) fusions.push_back(fuseTrack(tr));

  // A track of the given members (from tracks of one class), in frame order as a track gathers them.
  using Member = std::pair<const Track*, std::size_t>;
  auto assemble = [](std::vector<Member> picks) {
    std::stable_sort(picks.begin(), picks.end(),
                     [](const Member& x, const Member& y) { return x.first->members[x.second].frame_index < y.first->members[y.second].frame_index; });
    Track t;
    t.cls = picks.front().first->cls;
    t.canopy_aspect = picks.front().first->canopy_aspect;
    for (const auto& [src, k] : picks) {
      const LiftedObservation& o = src->members[k];
      const double w = src->weights[k];
      t.w += w;
      t.sum_xy += w * o.foot_W.head<2>();
      t.sum_xx += w * o.foot_W.head<2>().squaredNorm();
      t.sum_r += w * o.radius;
      t.sum_z += w * o.foot_W.z();
      (o.height_measured ? t.w_h_measured : t.w_h_default) += w;
      (o.height_measured ? t.sum_h_measured : t.sum_h_default) += w * o.height;
      t.confidences.push_back(src->confidences[k]);
      t.members.push_back(o);
      t.weights.push_back(w);
      t.part_of.push_back(src->part_of[k]);
      t.first_frame = t.first_frame < 0 ? o.frame_index : std::min(t.first_frame, o.frame_index);
      t.last_frame = std::max(t.last_frame, o.frame_index);
    }
    return t;
  };
  auto allOf = [](const Track& t) {
    std::vector<Member> m;
    for (std::size_t k = 0; k < t.members.size(); ++k) m.emplace_back(&t, k);
    return m;
  };

  // One building, several tracks (boxes of parts of it, or a tall building's nadir views whose
  // ground boxes did not meet): two buildings cannot stand on one footprint, so fitted footprints
  // that overlap by part_box_share of the smaller are one building when the fit over both tracks'
  // views passes the gates. Most overlap first; the merged track takes the earlier one's place.
  const double share = cfg_.part_box_share;
  while (share > 0.0 && cfg_.parallax.enabled) {
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // -overlap, i, j
    for (std::size_t i = 0; i < tracks.size(); ++i)
      for (std::size_t j = i + 1; j < tracks.size(); ++j)
        if (fusions[i].fitted && fusions[j].fitted) {
          const double o = footprintOverlap(*fusions[i].fit, *fusions[j].fit);
          if (o >= share) pairs.emplace_back(-o, i, j);
        }
    std::sort(pairs.begin(), pairs.end());
    bool merged = false;
    for (const auto& [neg_overlap, i, j] : pairs) {
      std::vector<Member> picks = allOf(tracks[i]);
      for (const Member& m : allOf(tracks[j])) picks.push_back(m);
      Track both = assemble(std::move(picks));
      TrackFusion joint = fuseTrack(both, true);
      log::debug("fusion: building tracks of {} and {} boxes, fitted footprints {:.0f} % overlapping: {}", tracks[i].members.size(),
                 tracks[j].members.size(), -100.0 * neg_overlap, joint.fitted ? "one building" : "kept apart (their joint fit fails the gates)");
      if (!joint.fitted) continue;
      tracks[i] = std::move(both);
      fusions[i] = std::move(joint);
      tracks.erase(tracks.begin() + static_cast<std::ptrdiff_t>(j));
      fusions.erase(fusions.begin() + static_cast<std::ptrdiff_t>(j));
      merged = true;
      break;
    }
    if (!merged) break;
  }

  // In a building track without a fit, a near-nadir box with part_box_share of its area inside a
  // fitted building's projected box in that view is a part of that building (a facade, a roof
  // section), or its whole box that joined another track: that building's box covers it, and it
  // leaves the track. A track left without boxes is left out; the rest is fused again.
  std::vector<bool> part(tracks.size(), false);
  if (share > 0.0 && cfg_.parallax.enabled)
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      if (tracks[i].cls != ObstacleClass::Building || fusions[i].fitted) continue;
      std::vector<Member> rest;
      for (std::size_t k = 0; k < tracks[i].members.size(); ++k) {
        const LiftedObservation& v = tracks[i].members[k];
        bool covered = false;
        for (std::size_t j = 0; j < tracks.size() && !covered && v.camera.width > 0 && nearNadir(v); ++j) {
          if (j == i || !fusions[j].fitted) continue;
          const ParallaxBox& p = *fusions[j].fit;
          const auto b = buildingBox(p.centre_W, p.centre_W.z(), p.hx, p.hy, p.h - p.roof, p.roof, v.camera, v.T_W_C);
          covered = b && shareInside(v.box_px, {b->x1, b->y1, b->x2, b->y2}) >= share;
        }
        if (!covered) rest.emplace_back(&tracks[i], k);
      }
      if (rest.size() == tracks[i].members.size()) continue;
      log::debug("fusion: {} of a building track's {} boxes lie inside a fitted building's projected box{}",
                 tracks[i].members.size() - rest.size(), tracks[i].members.size(), rest.empty() ? ": the track is left out" : "");
      if (rest.empty()) {
        part[i] = true;
        continue;
      }
      Track t = assemble(std::move(rest));
      fusions[i] = fuseTrack(t);
      tracks[i] = std::move(t);
    }

  std::vector<FusedObstacle> out;
  int next_id = 1;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    if (part[i]) continue;
    char id[32];
    std::snprintf(id, sizeof id, "%04d", next_id++);
    FusedObstacle f = std::move(fusions[i].f);
    f.obstacle.id = cfg_.id_prefix + id;
    const TrackFusion& tf = fusions[i];
    if (tf.fit_tried) {
      if (const auto& p = tf.fit) {
        log::debug("parallax fit of {}: {} views, height {:.2f} m (sigma {:.2f}; gable rise {:.2f}), {:.1f} x {:.1f} m, rms {:.2f} px, "
                   "outliers {:.0f} %{}",
                   f.obstacle.id, p->views, p->h, p->sigma_h, p->roof, 2 * p->hx, 2 * p->hy, p->rms_px, 100.0 * p->outlier_share,
                   tf.fitted ? "" : " (refused)");
        if (log::level() <= log::Level::Debug) {
          std::vector<const LiftedObservation*> views;
          for (const auto& v : tf.views) views.push_back(&v);
          logViewResiduals(views, *p, cfg_.parallax.border_px);
        }
      } else {
        log::debug("parallax fit of {}: {} views, no solution", f.obstacle.id, tf.views.size());
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<gapf::Obstacle> planningObstacles(const std::vector<FusedObstacle>& fused) {
  std::vector<gapf::Obstacle> out;
  out.reserve(fused.size());
  for (const auto& f : fused) out.push_back(f.obstacle);
  return out;
}

}  // namespace gapf::mapping
