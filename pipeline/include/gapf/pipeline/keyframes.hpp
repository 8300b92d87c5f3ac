#pragma once
// Which frames of a sequence `gapf run` detects (`--keyframes auto|all|step:K`), chosen from the
// telemetry alone, before any pixel is decoded (pipeline/README-keyframes.md, "Keyframes").
//
// auto: a frame is a keyframe when, since the last keyframe, the camera has moved more than
// max_distance_m, or turned more than max_turn_deg (heading or gimbal pitch), or the overlap
// (intersection over union) of the two flat-ground footprints has fallen below min_overlap. The
// first frame with a pose is always one. A keyframe that cannot be used (unreadable) is not the
// reference: the next frame is judged against the last keyframe that was detected.
#include "gapf/common/input_error.hpp"
#include "gapf/common/camera.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/mapping/terrain.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gapf::pipeline {

struct KeyframeConfig {
  enum class Rule { Auto, All, Step };
  Rule rule = Rule::Auto;
  int step = 1;  // Step: every step-th frame (index % step == 0)
  // Auto thresholds. Defaults measured on rendered 30 fps flights (pipeline/README-keyframes.md,
  // "Keyframes"): at 10 m/s the distance rule takes 1 frame in 6.
  double max_distance_m = 1.8;
  double max_turn_deg = 10.0;
  double min_overlap = 0.75;
  // The flat ground of the footprint (W's z), and how far a corner ray that grazes or misses the
  // ground is followed (horizontal metres from the camera).
  double ground_z = 0.0;
  double max_range_m = 300.0;
};

// "auto", "all", "step:K", or "auto:B,T,O" (thresholds: metres, degrees, overlap in (0, 1]).
// Throws InputError naming the option and the expected forms.
KeyframeConfig parseKeyframes(const std::string& text);
std::string keyframeRuleName(const KeyframeConfig& cfg);  // "auto", "all" or "step:K"

// Where the four image corners' rays meet the ground (a polygon in W's x, y): the DEM when `dem`
// is given and not flat, else the plane z = ground_z (groundReach in coverage.hpp, the rule the
// coverage verdict uses). A corner whose ray misses the ground or meets it further than
// max_range_m away is put at max_range_m along the ray's horizontal direction.
std::vector<Eigen::Vector2d> groundFootprint(const CameraIntrinsics& K, const Transform& T_W_C, double ground_z,
                                             double max_range_m, const mapping::Terrain* dem = nullptr);
// Intersection over union of two convex footprints (0 when either is degenerate).
double footprintOverlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

class KeyframeSelector {
 public:
  // motion_known = false (one fixed pose for every frame): auto cannot judge motion and takes
  // every frame.
  explicit KeyframeSelector(KeyframeConfig cfg, bool motion_known = true);

  // Needed by the overlap rule; until it is set (before the first keyframe) overlap is not used.
  void setCamera(const CameraIntrinsics& K) { camera_ = K; }
  // The overlap rule's footprints meet this ground (a DEM) instead of the plane z = ground_z.
  void setTerrain(std::shared_ptr<const mapping::Terrain> terrain) { terrain_ = std::move(terrain); }

  // By index alone: can frame `index` be a keyframe at all (step:K, or everything)?
  bool candidate(int index) const;
  // Is this frame, at this pose, a keyframe? (Call for candidates with a resolved pose.)
  bool wants(const mapping::FramePose& pose) const;
  // The frame was detected: it becomes the reference of the next decisions.
  void accept(int index, const mapping::FramePose& pose);

  const std::vector<int>& used() const { return used_; }
  const KeyframeConfig& config() const { return cfg_; }
  // For path.json: the rule, its thresholds (auto), why each keyframe was taken, the indices.
  nlohmann::json toJson() const;

 private:
  enum Reason { kFirst, kDistance, kTurn, kOverlap, kEvery, kReasons };
  Reason reason(const mapping::FramePose& pose) const;  // kReasons = not a keyframe

  KeyframeConfig cfg_;
  bool motion_known_;
  std::optional<CameraIntrinsics> camera_;
  std::shared_ptr<const mapping::Terrain> terrain_;
  std::optional<mapping::FramePose> last_;
  std::vector<Eigen::Vector2d> last_footprint_;
  std::vector<int> used_;
  int reasons_[kReasons] = {0, 0, 0, 0, 0};
};

// Keyframes a selector in its current state would take among frames [from, total), every one
// assumed readable: the plan behind the progress line's "detected n/N" and its time left.
int plannedKeyframes(KeyframeSelector selector, int from, int total,
                     const std::function<std::optional<mapping::FramePose>(int)>& pose_of);

// Time left of a sequence, from the mean cost so far of a keyframe (decode, detect, lift) and of
// a frame passed over (grab).
struct KeyframeEta {
  int planned = -1;  // keyframes in the whole sequence (-1: not known yet)
  void skipped(double s) {
    skip_s_ += s;
    ++skips_;
  }
  void detected(double s) {
    key_s_ += s;
    ++keys_;
  }
  // Seconds left after `read` of `total` frames; -1 when it cannot be told.
  double left(int read, int total) const;

 private:
  double skip_s_ = 0, key_s_ = 0;
  int skips_ = 0, keys_ = 0;
};

}  // namespace gapf::pipeline
