#pragma once
// Ground coverage of a sequence: which ground (flat at z = ground_z, or a DEM's) the used frames observed, and
// how much of the planned path lies over ground no frame saw. A path over unobserved ground was
// planned against a map that cannot know what stands there (e.g. a pose file that stops after 3
// of 40 frames gave an "exact" path 1.96 m inside a tree the full sequence maps).
//
// Each frame's footprint is the polygon where rays through the image border meet the ground,
// cut at the lifting range (a ray above the horizon, or hitting beyond the range, ends at the
// range): the same limit beyond which detections are not lifted. The union is rasterised with
// OpenCV (cv::fillPoly) for the path test.
#include "gapf/common/camera.hpp"
#include "gapf/common/frames.hpp"
#include "gapf/mapping/terrain.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gapf::pipeline {

struct CoverageConfig {
  double cell_m = 0.25;  // raster cell of the observed-ground union [m]
  int border_samples = 8;  // rays per image side for a footprint polygon (distortion-free pixels)
  // A path with more than this fraction of its length over unobserved ground fails the sequence
  // (status "unobserved", exit 1), as does an unobserved start or goal. README "Coverage".
  double max_unobserved_fraction = 0.05;
  // More than this fraction of the frames considered (after --frame-step) skipped fails the
  // sequence (status "too_few_frames", exit 1).
  double max_skipped_fraction = 0.5;
};

struct PathCoverage {
  double length_m = 0.0;       // the path's length (horizontal and vertical)
  double unobserved_m = 0.0;   // of it, over ground no used frame observed
  double fraction = 0.0;       // unobserved_m / length_m (0 for a zero-length path)
  bool start_observed = false, goal_observed = false;
  double observed_area_m2 = 0.0;
};

// Where a ray from a camera at p_W along d_W (any length) ends on the ground, as a horizontal
// offset from p_W: on `dem` when one is given and not flat, else on the plane z = ground_z (met
// only from above it). The offset is cut at max_range_m horizontal metres; a ray that misses the
// ground (above the horizon, beyond the range, off the DEM) ends at max_range_m along its
// horizontal direction. nullopt for a ray with no horizontal direction that meets no ground.
struct GroundReach {
  Eigen::Vector2d offset_W;
  bool meets_ground = false;
};
std::optional<GroundReach> groundReach(const Vec3& p_W, const Vec3& d_W, double ground_z, const mapping::Terrain* dem,
                                       double max_range_m);

class GroundCoverage {
 public:
  GroundCoverage(double ground_z, double max_range_m, CoverageConfig config = {});
  // Over a DEM (a terrain that is not flat) the border rays meet its ground instead of the plane
  // z = ground_z: a slope rising towards the camera shortens the footprint, one falling away
  // lengthens it. Set before the first addFrame.
  void setTerrain(std::shared_ptr<const mapping::Terrain> terrain) { terrain_ = std::move(terrain); }
  // Adds the footprint of a camera with intrinsics `k` at pose T_W_C.
  void addFrame(const CameraIntrinsics& k, const Transform& T_W_C);
  // Footprint polygons (E, N in W), one per frame that sees any ground.
  const std::vector<std::vector<Eigen::Vector2d>>& footprints() const { return footprints_; }
  // The path's (polyline through `path_W`) length over unobserved ground, sampled every cell/2,
  // and whether the ground under the start and goal was observed.
  PathCoverage assess(const std::vector<Vec3>& path_W, const Vec3& start_W, const Vec3& goal_W) const;

 private:
  double ground_z_, max_range_m_;
  CoverageConfig config_;
  std::shared_ptr<const mapping::Terrain> terrain_;
  std::vector<std::vector<Eigen::Vector2d>> footprints_;
};

// The verdict on a sequence: "" = fine, else the failing status ("too_few_frames" or
// "unobserved") and `why` a sentence for path.json's message.
struct CoverageVerdict {
  std::string status;
  std::string why;
};
CoverageVerdict judgeCoverage(const PathCoverage& c, int frames_used, int frames_skipped, const CoverageConfig& config);

// path.json's "coverage" object: the figures, the thresholds, and the footprints (rounded to cm)
// that `gapf plot` shades.
nlohmann::json coverageJson(const GroundCoverage& g, const PathCoverage& c, const CoverageConfig& config,
                            bool allow_unobserved);

// Adds "coverage" to a sequence's path document and judges it. When the planner's status is
// "exact" but the verdict fails, the document's status becomes the verdict's ("planner_status"
// keeps the planner's) unless `allow_unobserved`, which only records a warning in the message.
// Returns the document's status.
// A check after planning that the sequence failed (coverage, the DEM's ground): an `exact` path.json
// takes `status`, keeps the planner's as `planner_status`, and its message starts with `why`;
// any other status stays and `why` is appended. Returns the document's status.
std::string failSequence(nlohmann::json& doc, const std::string& status, const std::string& why);

std::string applyCoverage(nlohmann::json& doc, const GroundCoverage& g, const std::vector<Vec3>& path_W, const Vec3& start_W,
                          const Vec3& goal_W, int frames_used, int frames_skipped, const CoverageConfig& config,
                          bool allow_unobserved);

// The footprints back from a path document's "coverage" (empty when there is none or it is
// malformed: the plot then shades nothing).
std::vector<std::vector<Eigen::Vector2d>> footprintsFromJson(const nlohmann::json& doc);

}  // namespace gapf::pipeline
