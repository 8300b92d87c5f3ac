#pragma once
// Lifting one 2D detection into a 3D obstacle estimate with the camera model and pose (README,
// "Lifting"): the box end nearest the nadir vanishing point (the bottom edge in oblique views) is
// the object's foot on flat ground z = ground_z; the far end gives the height on the vertical
// through the foot; the box width at that depth gives the width. Then an optional least-squares
// refinement fits the class's 3D shape so that its projected bounding box matches the detection.
#include "gapf/common/camera.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/mapping/terrain.hpp"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace gapf::mapping {

// A kept detection in raw image pixels (mapping's own type, so mapping does not depend on detect).
struct Detection2D {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;  // box corners, x1 < x2, y1 < y2
  ObstacleClass cls = ObstacleClass::Tree;
  double confidence = 1.0;
};

struct LiftConfig {
  double ground_z = 0.0;      // flat ground height in W [m], where the Lifter is given no terrain
  double max_range_m = 150.0;  // horizontal camera-to-object distance beyond which boxes are rejected
  // Rays that point down by less than this (sin of the depression angle) never reach usable
  // ground: rejected as "does not hit the ground in front of the camera".
  double min_ray_depression = 0.02;
  // Height from the far box edge is used only when that ray is at least this far from vertical;
  // otherwise (nadir views) the class default height applies.
  double min_top_ray_angle_deg = 8.0;
  double max_height_m = 120.0;  // a measured height above this is replaced by the class default
  // Class defaults used where the view gives no height, indexed by ObstacleClass
  // (tree, pole, sign, building).
  std::array<double, 4> default_height_m{8.0, 8.0, 3.0, 10.0};
  double min_radius_m = 0.05;
  double min_box_px = 2.0;        // smaller boxes are rejected
  double border_margin_px = 1.0;  // a box edge this close to the image border is truncated
  bool reject_truncated_foot = true;  // the foot edge cut by the image border: reject
  int min_uncut_edges = 3;  // fewer box edges inside the image leave the shape undetermined: reject
  // A building cut by the border at a side (not only at its far end) shows only part of its
  // footprint. Rejected if set; else mapped as the part in view (its visible size held fixed, the
  // fit only places it: a free fit would invent the hidden part), flagged truncated. A building the
  // UAV flies past is often never in view whole, and leaving it out of the map is the worse error.
  bool reject_building_side_cut = false;
  // Such a partial building needs its foot edge and at least this many edges in all inside the image.
  int partial_building_min_uncut_edges = 2;
  // Tree crowns are modelled as spheroids, vertical semi-axis = aspect x horizontal radius
  // (crowns are commonly wider than tall; 1 = a sphere). The planning obstacle is the sphere of the
  // horizontal radius around the crown's centre, which contains the crown.
  double tree_canopy_aspect = 0.75;
  // Seen from above, a crown hiding its trunk's foot has no ground contact in the image, and its
  // box fits any crown scaled about the camera. Then the fit takes the clear height under the
  // crown to be about this (a soft prior, `tree_clear_height_weight` px per metre).
  double tree_clear_height_m = 2.0;
  double tree_clear_height_weight = 3.0;
  double tree_max_clear_height_m = 6.0;  // above this, a clear height is penalised as implausible
  bool refine = true;            // least-squares shape fit (README)
  int refine_iterations = 30;
  double refine_max_rms_px = 4.0;  // a fit worse than this falls back to the direct estimate
};

struct LiftedObservation {
  ObstacleClass cls = ObstacleClass::Tree;
  double confidence = 1.0;
  Vec3 foot_W = Vec3::Zero();  // centre of the object's footprint on the ground (z: the terrain there)
  double radius = 0.0;         // column/sphere radius, box half-width
  double height = 0.0;         // top above the ground
  bool height_measured = false;  // false: class default (nadir or truncated top)
  double range_m = 0.0;          // horizontal distance camera -> foot
  double fit_rms_px = 0.0;       // projected-box residual of the final estimate
  bool truncated = false;        // some box edge was cut by the image border (fusion weighs it less)
  double canopy_aspect = 1.0;    // trees: crown vertical / horizontal semi-axis (LiftConfig)
  int frame_index = -1;
  Vec3 camera_W = Vec3::Zero();  // the camera centre of the view (pose-noise model in fusion)
  // The view itself, for fits over several views in fusion (heights from parallax): the
  // undistorted box (x1, y1, x2, y2), which of its edges the image border cut (left, top, right,
  // bottom), the camera and its pose.
  std::array<double, 4> box_px{0, 0, 0, 0};
  std::array<bool, 4> edge_cut{false, false, false, false};
  CameraIntrinsics camera;
  Transform T_W_C = Transform::Identity();
  // Buildings: the box of the ground points (z = ground) under the image box's corners. The
  // building's base lies inside it in every view, so views of one building share it (fusion's
  // association for near-nadir views). Empty (isEmpty()) when a corner ray misses the ground.
  Eigen::AlignedBox2d ground_box;

  // Tree -> Sphere (radius, centred on the crown whose top is at `height`), Pole/Sign -> Column,
  // Building -> Box.
  gapf::Obstacle toObstacle(const std::string& id = {}) const;
};

struct LiftResult {
  std::optional<LiftedObservation> observation;
  std::string rejected;  // why, when there is no observation
};

// The axis-aligned pixel box of an obstacle's projection (undistorted pixels); std::nullopt when
// part of it is behind the camera. Spheres are exact; columns are sampled (64 points per rim);
// boxes use their 8 corners. projectedSpheroidBox: a vertical spheroid (horizontal semi-axis a,
// vertical b), exact through its dual quadric.
// `trunk_to_z`: a sphere or column also gets a vertical segment from its centre / base axis down
// to that height (a tree's trunk, a sign's post); std::nullopt: the shape alone.
struct PixelBox {
  double x1, y1, x2, y2;
};
std::optional<PixelBox> projectedBox(const gapf::Obstacle& o, const CameraIntrinsics& k,
                                     const Transform& T_W_C,
                                     std::optional<double> trunk_to_z = std::nullopt);
std::optional<PixelBox> projectedSpheroidBox(const Vec3& centre_W, double a, double b,
                                             const CameraIntrinsics& k, const Transform& T_W_C);

class Lifter {
 public:
  // `terrain`: the ground the foot rays meet (terrain.hpp); none: flat at cfg.ground_z.
  Lifter(const CameraIntrinsics& k, LiftConfig cfg = {}, std::shared_ptr<const Terrain> terrain = nullptr);
  const LiftConfig& config() const { return cfg_; }
  const Terrain& terrain() const { return *terrain_; }
  LiftResult lift(const Detection2D& d, const Transform& T_W_C, int frame_index = -1) const;

 private:
  CameraIntrinsics k_;
  LiftConfig cfg_;
  Undistorter undistort_;
  std::shared_ptr<const Terrain> terrain_;
};

}  // namespace gapf::mapping
