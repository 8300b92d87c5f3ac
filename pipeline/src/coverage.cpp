#include "gapf/pipeline/coverage.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace gapf::pipeline {
namespace {

// The observed-ground union as a raster: cell (row, col) covers
// [x0 + col * cell, x0 + (col + 1) * cell) x [y0 + row * cell, ...).
struct Raster {
  double x0 = 0, y0 = 0, cell = 1;
  cv::Mat observed;  // CV_8U, 255 = observed
  bool at(const Eigen::Vector2d& p) const {
    const double c = std::floor((p.x() - x0) / cell), r = std::floor((p.y() - y0) / cell);
    if (!(c >= 0 && r >= 0 && c < observed.cols && r < observed.rows)) return false;
    return observed.at<uchar>(static_cast<int>(r), static_cast<int>(c)) != 0;
  }
};

Raster rasterise(const std::vector<std::vector<Eigen::Vector2d>>& polygons, const std::vector<Vec3>& extra,
                 double cell_m) {
  Raster r;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  for (const auto& poly : polygons)
    for (const auto& p : poly) add(p.x(), p.y());
  for (const Vec3& p : extra) add(p.x(), p.y());
  if (x0 > x1 || polygons.empty()) return r;  // nothing observed: every lookup is false
  // The raster stays below ~16 M cells whatever the extent: the cell grows instead.
  const double span = std::max(x1 - x0, y1 - y0) + 2.0 * cell_m;
  r.cell = std::max(cell_m, span / 4096.0);
  r.x0 = x0 - r.cell;
  r.y0 = y0 - r.cell;
  const int cols = static_cast<int>(std::ceil((x1 - r.x0) / r.cell)) + 2;
  const int rows = static_cast<int>(std::ceil((y1 - r.y0) / r.cell)) + 2;
  r.observed = cv::Mat::zeros(rows, cols, CV_8U);
  constexpr int kShift = 4;  // sub-cell vertex precision (1/16 cell)
  std::vector<std::vector<cv::Point>> pts;
  for (const auto& poly : polygons) {
    std::vector<cv::Point> q;
    for (const auto& p : poly)  // fillPoly puts integer coordinates at cell centres
      q.emplace_back(static_cast<int>(std::lround(((p.x() - r.x0) / r.cell - 0.5) * (1 << kShift))),
                     static_cast<int>(std::lround(((p.y() - r.y0) / r.cell - 0.5) * (1 << kShift))));
    pts.push_back(std::move(q));
  }
  // One polygon at a time: fillPoly on several fills by the even-odd rule, and footprints overlap.
  for (const auto& q : pts) cv::fillPoly(r.observed, std::vector<std::vector<cv::Point>>{q}, cv::Scalar(255), cv::LINE_8, kShift);
  return r;
}

}  // namespace

std::optional<GroundReach> groundReach(const Vec3& p_W, const Vec3& d_W, double ground_z, const mapping::Terrain* dem,
                                       double max_range_m) {
  const double run = d_W.head<2>().norm();
  if (dem && !dem->isFlat()) {
    if (run < 1e-9 && d_W.z() >= 0) return std::nullopt;  // straight up
    const double max_s = run > 1e-9 ? max_range_m / run : (p_W.z() - dem->minHeight() + 1.0) / -d_W.z();
    if (const auto hit = dem->intersect(p_W, d_W, max_s)) return GroundReach{hit->head<2>() - p_W.head<2>(), true};
  } else if (d_W.z() < -1e-9 && p_W.z() > ground_z) {
    const double t = (ground_z - p_W.z()) / d_W.z();
    Eigen::Vector2d reach = t * d_W.head<2>();
    if (reach.norm() > max_range_m) reach *= max_range_m / reach.norm();
    return GroundReach{reach, true};
  }
  if (run < 1e-9) return std::nullopt;
  return GroundReach{max_range_m * d_W.head<2>().normalized(), false};
}

GroundCoverage::GroundCoverage(double ground_z, double max_range_m, CoverageConfig config)
    : ground_z_(ground_z), max_range_m_(max_range_m), config_(config) {}

void GroundCoverage::addFrame(const CameraIntrinsics& k, const Transform& T_W_C) {
  const Vec3 p_W = T_W_C.translation();
  const mapping::Terrain* dem = terrain_ && !terrain_->isFlat() ? terrain_.get() : nullptr;
  if (!p_W.allFinite()) return;
  if (dem) {
    const auto z = dem->heightAt(p_W.x(), p_W.y());
    if (!z || !(p_W.z() > *z)) return;  // at or below the ground, or off the DEM: it sees none
  } else if (!(p_W.z() > ground_z_)) {
    return;
  }
  const int n = std::max(1, config_.border_samples);
  std::vector<Eigen::Vector2d> border;
  for (int side = 0; side < 4; ++side)
    for (int i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) / n;
      const double w = k.width, h = k.height;
      const Eigen::Vector2d px = side == 0 ? Eigen::Vector2d(s * w, 0) : side == 1 ? Eigen::Vector2d(w, s * h)
                               : side == 2 ? Eigen::Vector2d(w - s * w, h) : Eigen::Vector2d(0, h - s * h);
      border.push_back(px);
    }
  std::vector<Eigen::Vector2d> poly;
  bool hits_ground = false;
  for (const auto& px : border) {
    const auto reach = groundReach(p_W, T_W_C.rotation() * k.ray(px), ground_z_, dem, max_range_m_);
    if (!reach) continue;
    hits_ground = hits_ground || reach->meets_ground;
    poly.push_back(p_W.head<2>() + reach->offset_W);
  }
  if (hits_ground && poly.size() >= 3) footprints_.push_back(std::move(poly));
}

PathCoverage GroundCoverage::assess(const std::vector<Vec3>& path_W, const Vec3& start_W, const Vec3& goal_W) const {
  std::vector<Vec3> extra = path_W;
  extra.push_back(start_W);
  extra.push_back(goal_W);
  const Raster r = rasterise(footprints_, extra, config_.cell_m);
  PathCoverage c;
  c.start_observed = r.at(start_W.head<2>());
  c.goal_observed = r.at(goal_W.head<2>());
  if (!r.observed.empty()) c.observed_area_m2 = cv::countNonZero(r.observed) * r.cell * r.cell;
  const double step = 0.5 * r.cell;
  for (size_t i = 1; i < path_W.size(); ++i) {
    const Vec3 a = path_W[i - 1], b = path_W[i];
    const double len = (b - a).norm();
    if (!std::isfinite(len)) continue;
    c.length_m += len;
    const int n = std::max(1, static_cast<int>(std::ceil(std::min(len, 1e7) / step)));
    for (int j = 0; j < n; ++j) {
      const Vec3 mid = a + (b - a) * ((j + 0.5) / n);
      if (!r.at(mid.head<2>())) c.unobserved_m += len / n;
    }
  }
  c.fraction = c.length_m > 0 ? c.unobserved_m / c.length_m : 0.0;
  return c;
}

CoverageVerdict judgeCoverage(const PathCoverage& c, int frames_used, int frames_skipped, const CoverageConfig& config) {
  const int considered = frames_used + frames_skipped;
  char buf[256];
  if (considered > 0 && frames_skipped > config.max_skipped_fraction * considered) {
    std::snprintf(buf, sizeof buf, "%d of %d frames skipped (more than %.0f%%): too few frames observed the ground", frames_skipped,
                  considered, 100.0 * config.max_skipped_fraction);
    return {"too_few_frames", buf};
  }
  if (!c.start_observed || !c.goal_observed) {
    std::snprintf(buf, sizeof buf, "no used frame observed the ground under the %s",
                  !c.start_observed && !c.goal_observed ? "start and the goal" : !c.start_observed ? "start" : "goal");
    return {"unobserved", buf};
  }
  if (c.fraction > config.max_unobserved_fraction) {
    std::snprintf(buf, sizeof buf, "%.1f m of the %.1f m path (%.0f%%, more than %.0f%%) lies over ground no used frame observed",
                  c.unobserved_m, c.length_m, 100.0 * c.fraction, 100.0 * config.max_unobserved_fraction);
    return {"unobserved", buf};
  }
  return {};
}

nlohmann::json coverageJson(const GroundCoverage& g, const PathCoverage& c, const CoverageConfig& config, bool allow_unobserved) {
  nlohmann::json polys = nlohmann::json::array();
  for (const auto& poly : g.footprints()) {
    nlohmann::json q = nlohmann::json::array();
    for (const auto& p : poly) q.push_back({std::round(p.x() * 100.0) / 100.0, std::round(p.y() * 100.0) / 100.0});
    polys.push_back(q);
  }
  return {{"path_length_m", c.length_m},
          {"path_unobserved_m", c.unobserved_m},
          {"path_unobserved_fraction", c.fraction},
          {"start_observed", c.start_observed},
          {"goal_observed", c.goal_observed},
          {"observed_area_m2", c.observed_area_m2},
          {"max_unobserved_fraction", config.max_unobserved_fraction},
          {"max_skipped_fraction", config.max_skipped_fraction},
          {"allow_unobserved", allow_unobserved},
          {"footprints", polys}};
}

std::vector<std::vector<Eigen::Vector2d>> footprintsFromJson(const nlohmann::json& doc) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  if (!doc.is_object() || !doc.contains("coverage") || !doc["coverage"].is_object()) return out;
  const auto& c = doc["coverage"];
  if (!c.contains("footprints") || !c["footprints"].is_array()) return out;
  for (const auto& poly : c["footprints"]) {
    if (!poly.is_array()) continue;
    std::vector<Eigen::Vector2d> q;
    for (const auto& p : poly)
      if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number()) {
        const Eigen::Vector2d v(p[0].get<double>(), p[1].get<double>());
        if (v.allFinite()) q.push_back(v);
      }
    if (q.size() >= 3) out.push_back(std::move(q));
  }
  return out;
}

}  // namespace gapf::pipeline

namespace gapf::pipeline {

std::string applyCoverage(nlohmann::json& doc, const GroundCoverage& g, const std::vector<Vec3>& path_W, const Vec3& start_W,
                          const Vec3& goal_W, int frames_used, int frames_skipped, const CoverageConfig& config,
                          bool allow_unobserved) {
  const PathCoverage c = g.assess(path_W, start_W, goal_W);
  doc["coverage"] = coverageJson(g, c, config, allow_unobserved);
  std::string status = doc.value("status", "");
  const CoverageVerdict v = judgeCoverage(c, frames_used, frames_skipped, config);
  doc["coverage"]["verdict"] = v.status.empty() ? std::string("observed") : v.status;
  if (v.status.empty()) return status;
  if (allow_unobserved) {
    const std::string message = doc.value("message", "");
    doc["message"] = message + (message.empty() ? "" : "; ") + "coverage (allowed by --allow-unobserved): " + v.why;
    return status;
  }
  return failSequence(doc, v.status, "coverage: " + v.why);
}

std::string failSequence(nlohmann::json& doc, const std::string& status, const std::string& why) {
  std::string current = doc.value("status", "");
  std::string message = doc.value("message", "");
  if (current == "exact") {
    doc["planner_status"] = current;
    current = status;
    doc["status"] = current;
    message = why + (message.empty() ? "" : "; planner: " + message);
  } else {
    message += std::string(message.empty() ? "" : "; ") + why;
  }
  doc["message"] = message;
  return current;
}

}  // namespace gapf::pipeline
