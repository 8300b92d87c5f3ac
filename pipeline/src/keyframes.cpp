#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/pipeline/keyframes.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gapf::pipeline {

namespace {

const char* kForms = "expected auto, all, step:K (K >= 1) or auto:B,T,O (metres, degrees, overlap in (0, 1])";

double number(const std::string& item, const std::string& text) {
  try {
    size_t used = 0;
    const double v = std::stod(item, &used);
    if (used == item.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw InputError("--keyframes: '" + text + "': '" + item + "' is not a number (" + kForms + ")");
}

// |a - b| in degrees on the circle.
double angleBetween(double a_deg, double b_deg) {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

std::vector<cv::Point2f> toCv(const std::vector<Eigen::Vector2d>& poly) {
  std::vector<cv::Point2f> pts;
  for (const auto& p : poly) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return pts;
}

}  // namespace

KeyframeConfig parseKeyframes(const std::string& text) {
  KeyframeConfig cfg;
  if (text == "auto") return cfg;
  if (text == "all") {
    cfg.rule = KeyframeConfig::Rule::All;
    return cfg;
  }
  if (text.rfind("step:", 0) == 0) {
    const double k = number(text.substr(5), text);
    if (k < 1 || k != std::floor(k) || k > 1e6) throw InputError("--keyframes: '" + text + "': K must be a whole number >= 1");
    cfg.rule = KeyframeConfig::Rule::Step;
    cfg.step = static_cast<int>(k);
    return cfg;
  }
  if (text.rfind("auto:", 0) == 0) {
    std::vector<double> v;
    std::stringstream ss(text.substr(5));
    std::string item;
    while (std::getline(ss, item, ',')) v.push_back(number(item, text));
    if (v.size() != 3) throw InputError("--keyframes: '" + text + "': " + kForms);
    if (!(v[0] > 0) || !(v[1] > 0) || !(v[2] > 0 && v[2] <= 1))
      throw InputError("--keyframes: '" + text + "': B and T must be positive and O in (0, 1]");
    cfg.max_distance_m = v[0];
    cfg.max_turn_deg = v[1];
    cfg.min_overlap = v[2];
    return cfg;
  }
  throw InputError("--keyframes: '" + text + "': " + kForms);
}

std::string keyframeRuleName(const KeyframeConfig& cfg) {
  switch (cfg.rule) {
    case KeyframeConfig::Rule::Auto: return "auto";
    case KeyframeConfig::Rule::All: return "all";
    case KeyframeConfig::Rule::Step: return "step:" + std::to_string(cfg.step);
  }
  return "auto";
}

std::vector<Eigen::Vector2d> groundFootprint(const CameraIntrinsics& K, const Transform& T_W_C, double ground_z,
                                             double max_range_m, const mapping::Terrain* dem) {
  const Vec3 p_W = T_W_C.translation();
  const double w = K.width, h = K.height;
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, h), Eigen::Vector2d(0, h)}) {
    const auto reach = groundReach(p_W, T_W_C.linear() * K.ray(px), ground_z, dem, max_range_m);
    out.push_back(p_W.head<2>() + (reach ? reach->offset_W : Eigen::Vector2d::Zero()));
  }
  return out;
}

double footprintOverlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  // The clipped corners can make a quadrilateral slightly non-convex: use the hulls.
  std::vector<cv::Point2f> ha, hb, inter;
  cv::convexHull(toCv(a), ha);
  cv::convexHull(toCv(b), hb);
  if (ha.size() < 3 || hb.size() < 3) return 0.0;
  const double area_a = cv::contourArea(ha), area_b = cv::contourArea(hb);
  if (!(area_a > 0) || !(area_b > 0)) return 0.0;
  const double i = cv::intersectConvexConvex(ha, hb, inter, true);
  const double u = area_a + area_b - std::max(0.0, i);
  return u > 0 ? std::max(0.0, i) / u : 0.0;
}

KeyframeSelector::KeyframeSelector(KeyframeConfig cfg, bool motion_known) : cfg_(std::move(cfg)), motion_known_(motion_known) {
  if (cfg_.step < 1) throw InputError("keyframes: step must be >= 1");
}

bool KeyframeSelector::candidate(int index) const {
  return cfg_.rule != KeyframeConfig::Rule::Step || index % cfg_.step == 0;
}

KeyframeSelector::Reason KeyframeSelector::reason(const mapping::FramePose& pose) const {
  if (cfg_.rule != KeyframeConfig::Rule::Auto || !motion_known_) return kEvery;
  if (!last_ || !last_->p_W || !pose.p_W) return kFirst;
  if ((*pose.p_W - *last_->p_W).norm() > cfg_.max_distance_m) return kDistance;
  if (angleBetween(pose.heading_deg, last_->heading_deg) > cfg_.max_turn_deg ||
      std::abs(pose.pitch_deg - last_->pitch_deg) > cfg_.max_turn_deg)
    return kTurn;
  if (camera_ && !last_footprint_.empty()) {
    const auto fp = groundFootprint(*camera_, mapping::cameraPoseOf(pose), cfg_.ground_z, cfg_.max_range_m, terrain_.get());
    if (footprintOverlap(fp, last_footprint_) < cfg_.min_overlap) return kOverlap;
  }
  return kReasons;
}

bool KeyframeSelector::wants(const mapping::FramePose& pose) const { return reason(pose) != kReasons; }

void KeyframeSelector::accept(int index, const mapping::FramePose& pose) {
  const Reason r = reason(pose);
  ++reasons_[r == kReasons ? kEvery : r];
  used_.push_back(index);
  last_ = pose;
  last_footprint_.clear();
  if (camera_ && pose.p_W) last_footprint_ = groundFootprint(*camera_, mapping::cameraPoseOf(pose), cfg_.ground_z, cfg_.max_range_m, terrain_.get());
}

nlohmann::json KeyframeSelector::toJson() const {
  nlohmann::json j = {{"rule", keyframeRuleName(cfg_)}};
  if (cfg_.rule == KeyframeConfig::Rule::Auto) {
    j["max_distance_m"] = cfg_.max_distance_m;
    j["max_turn_deg"] = cfg_.max_turn_deg;
    j["min_overlap"] = cfg_.min_overlap;
    if (!motion_known_) j["fallback"] = "all: one fixed pose for every frame tells nothing about motion";
    else
      j["reasons"] = {{"first", reasons_[kFirst]}, {"distance", reasons_[kDistance]}, {"turn", reasons_[kTurn]},
                      {"overlap", reasons_[kOverlap]}};
  }
  j["frames"] = used_;
  return j;
}

int plannedKeyframes(KeyframeSelector selector, int from, int total,
                     const std::function<std::optional<mapping::FramePose>(int)>& pose_of) {
  int n = 0;
  for (int i = from; i < total; ++i) {
    if (!selector.candidate(i)) continue;
    const auto pose = pose_of(i);
    if (!pose || !pose->p_W || !selector.wants(*pose)) continue;
    selector.accept(i, *pose);
    ++n;
  }
  return n;
}

double KeyframeEta::left(int read, int total) const {
  if (planned < 0 || total <= 0 || keys_ == 0) return -1.0;
  const int keys_left = std::max(0, planned - keys_);
  const int others_left = std::max(0, total - read - keys_left);
  return key_s_ / keys_ * keys_left + (skips_ > 0 ? skip_s_ / skips_ : 0.0) * others_left;
}

}  // namespace gapf::pipeline
