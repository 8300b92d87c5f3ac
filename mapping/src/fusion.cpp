#include "gapf/mapping/fusion.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <tuple>

namespace gapf::mapping {

ObstacleFuser::ObstacleFuser(FusionConfig cfg) : cfg_(std::move(cfg)) {
  if (!(cfg_.gate_base_m >= 0.0) || !(cfg_.gate_size_factor >= 0.0) || !(cfg_.gate_range_factor >= 0.0))
    throw std::invalid_argument("fusion: gate parameters must be non-negative");
  if (cfg_.min_observations < 1) throw std::invalid_argument("fusion: min_observations must be >= 1");
  if (cfg_.confidence_top_k < 1) throw std::invalid_argument("fusion: confidence_top_k must be >= 1");
  if (!(cfg_.outlier_mads > 0.0) || !(cfg_.outlier_floor_m >= 0.0))
    throw std::invalid_argument("fusion: outlier_mads must be positive, outlier_floor_m >= 0");
  if (!(cfg_.truncated_weight > 0.0 && cfg_.truncated_weight <= 1.0))
    throw std::invalid_argument("fusion: truncated_weight must be in (0, 1]");
  const UncertaintyModel& u = cfg_.uncertainty;
  if (!(u.pose.gps_sigma_m >= 0.0) || !(u.pose.heading_sigma_deg >= 0.0) || !(u.pose.altitude_sigma_m >= 0.0))
    throw std::invalid_argument("fusion: gps_sigma_m, heading_sigma_deg and altitude_sigma_m must be >= 0");
  if (!(u.lift_sigma_m >= 0.0) || !(u.lift_sigma_per_m >= 0.0) || !(u.interval_sigmas >= 0.0))
    throw std::invalid_argument("fusion: lift_sigma_m, lift_sigma_per_m and interval_sigmas must be >= 0");
}

double ObstacleFuser::Track::height() const {
  // Heights measured by the view win over class defaults (nadir views), which only fill in.
  return w_h_measured > 0.0 ? sum_h_measured / w_h_measured : sum_h_default / w_h_default;
}

void ObstacleFuser::addFrame(const std::vector<LiftedObservation>& frame) {
  // Candidate pairs inside the gate, matched greedily nearest first, one observation per track
  // and frame (two detections in one frame are two objects).
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, obs, track
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto& o = frame[i];
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const Track& tr = tracks_[t];
      if (tr.cls != o.cls) continue;
      const double dist = (tr.mean() - o.foot_W.head<2>()).norm();
      const double gate = cfg_.gate_base_m + cfg_.gate_size_factor * (tr.radius() + o.radius) +
                          cfg_.gate_range_factor * o.range_m;
      if (dist < gate) pairs.emplace_back(dist, i, t);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> assigned(frame.size(), -1);
  std::vector<bool> used(tracks_.size(), false);
  for (const auto& [dist, i, t] : pairs) {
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
    tr.confidences.push_back(o.confidence);
    tr.members.push_back(o);
    tr.weights.push_back(w);
    tr.last_frame = o.frame_index;
  }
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

std::vector<FusedObstacle> ObstacleFuser::obstacles() const {
  std::vector<FusedObstacle> out;
  int next_id = 1;
  for (const Track& tr : tracks_) {
    const int n = static_cast<int>(tr.confidences.size());
    if (n < cfg_.min_observations) continue;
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
    if (tr.members.size() >= 4) {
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

    char id[32];
    std::snprintf(id, sizeof id, "%04d", next_id++);
    FusedObstacle f;
    f.obstacle = fused.toObstacle(cfg_.id_prefix + id);
    f.threat_distance = threatDistance(tr.cls, conf, cfg_.threat);  // Eq. 7
    f.observations = n;
    f.first_frame = tr.first_frame;
    f.last_frame = tr.last_frame;
    f.position_spread_m = std::sqrt(std::max(0.0, xx / w_sum - mean.squaredNorm()));
    f.height_measured = fused.height_measured;
    f.uncertainty = uncertaintyOf(tr, keep, fused, cfg_.uncertainty);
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
