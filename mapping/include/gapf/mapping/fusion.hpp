#pragma once
// Fusing per-frame observations of the same object into one obstacle (README, "Fusion").
#include "gapf/common/obstacle_class.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/mapping/terrain.hpp"
#include "gapf/common/obstacle.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace gapf::mapping {

// Telemetry errors that move every lifted foot of a view together (README, "Uncertainty").
// Defaults for consumer DJI aircraft without RTK: DJI's specifications give a GNSS hovering
// accuracy of +-1.5 m horizontally and +-0.5 m vertically; compass/gimbal yaw is good to a few
// degrees (a compass by 2-5 deg).
struct PoseNoise {
  double gps_sigma_m = 1.5;        // horizontal position, 1 sigma per axis (east, north)
  double heading_sigma_deg = 3.0;  // camera heading, 1 sigma
  double altitude_sigma_m = 0.5;   // height above the ground, 1 sigma (scales range and height)
};

// The uncertainty each fused obstacle carries (README, "Uncertainty"): a horizontal position
// covariance and an interval for the height of its top.
struct UncertaintyModel {
  PoseNoise pose;
  // Lifting error of one view that the spread of few observations cannot show: sigma =
  // lift_sigma_m + lift_sigma_per_m x range (horizontal, per axis).
  double lift_sigma_m = 0.2;
  double lift_sigma_per_m = 0.01;
  // Height interval: [h - below - n sigma_v, h + above + n sigma_v] for measured heights, with
  // n = interval_sigmas. `top_above_m` per class (tree, pole, sign, building) is what a view
  // systematically misses: a crown hides its trunk, so the clear height under it is a prior and
  // tree tops read up to 1.6 m low on the bundled sample's exact boxes (README, "Lifting").
  double interval_sigmas = 2.0;
  std::array<double, 4> top_above_m{1.5, 0.3, 0.3, 0.5};
  std::array<double, 4> top_below_m{1.0, 0.3, 0.6, 0.5};
  // Heights from class defaults (no view measured one) span what the class commonly is.
  std::array<double, 4> default_height_lower_m{2.0, 4.0, 1.5, 3.0};
  std::array<double, 4> default_height_upper_m{15.0, 15.0, 4.5, 20.0};
};

// Heights from parallax (README "Fusion"): a building seen from several positions is fitted as
// one box (centre, half-widths, height) whose projection matches every view's box, edges cut by
// the image border left out. Used for near-nadir views, where one view gives no height.
struct ParallaxConfig {
  bool enabled = true;
  double max_off_nadir_deg = 15.0;  // every view's optical axis within this of straight down
  int min_views = 2;
  double min_baseline_ratio = 0.1;  // largest horizontal distance between the views / their height above the object
  double max_rms_px = 6.0;          // RMS of the inlier edges; a worse fit keeps the views' own estimate
  double border_px = 6.0;           // box edges this close to the image border are left out
  double max_relative_sigma = 0.25; // sigma of the fitted height / the height
  int iterations = 40;
  // Cauchy loss over the edges' residuals (its scale): a detector's box that takes in the cast
  // shadow or a neighbour moves single edges by tens of pixels; such an edge (residual over 3
  // scales) is an outlier, and a fit with more than `max_outlier_share` of its edges outliers is
  // refused.
  double robust_scale_px = 3.0;
  double max_outlier_share = 0.35;
  // The box edges of near-nadir views show a building's outline, not what stands inside it on
  // the roof (air-conditioning units, vents, stair houses): a fitted top's interval reaches this
  // far above it (in place of top_above_m when larger).
  double roof_units_m = 2.0;
};

struct FusionConfig {
  // An observation joins a track of its class when their feet are closer (horizontally) than
  //   gate = gate_base_m + gate_size_factor * (r_track + r_obs) + gate_range_factor * range.
  double gate_base_m = 1.5;
  double gate_size_factor = 1.0;
  double gate_range_factor = 0.03;  // lifting error grows with range
  int min_observations = 1;         // tracks seen fewer times are dropped from the output
  // Weight factor of observations whose box was cut by the image border (their position and size
  // are less certain): they count fully only where nothing better was seen.
  double truncated_weight = 0.1;
  // Weight factor 1 / (1 + (range / range_scale_m)^2); 0 (default) disables it: on the rendered
  // checks (README) it did not help.
  double range_scale_m = 0.0;
  int confidence_top_k = 3;         // fused confidence = mean of the k highest confidences
  ThreatConfig threat;              // Eq. 7
  std::string id_prefix = "m";      // ids m0001, m0002, ... in order of first sighting
  // Final estimate: observations whose foot lies further than max(outlier_mads x MAD,
  // outlier_floor_m) from the weighted median foot are left out of the weighted mean (a bad lift
  // now and then must not drag a well-seen object). Needs at least 4 observations.
  double outlier_mads = 3.0;
  double outlier_floor_m = 0.5;
  // Near nadir, a building box with at least this share of its area inside a larger building box
  // of the same frame may be a part of that building (a facade, a roof section the detector boxed
  // again): a track made only of such boxes takes no box of the whole building and is left out of
  // the map (README "Fusion"). After fusion the same share makes one building of two fitted
  // tracks whose footprints overlap by it (when their joint fit passes the gates), and takes out
  // of an unfitted building track the boxes lying by it inside a fitted building's projected box.
  // 0: all three off.
  double part_box_share = 0.8;
  UncertaintyModel uncertainty;
  ParallaxConfig parallax;
};

// A fused obstacle's uncertainty (README, "Uncertainty"). Heights are above the obstacle's foot.
struct ObstacleUncertainty {
  Eigen::Matrix2d position_cov_m2 = Eigen::Matrix2d::Zero();  // horizontal foot position, E/N
  double sigma_h_m = 0.0;   // sqrt of the covariance's largest eigenvalue (major semi-axis)
  double sigma_v_m = 0.0;   // of the top's height
  double height_lower_m = 0.0, height_upper_m = 0.0;  // interval of the top's height
  double foot_z_m = 0.0;    // the ground under the obstacle in W (heights are above it)
};

struct FusedObstacle {
  gapf::Obstacle obstacle;  // fused shape, class and confidence (tau_i)
  double threat_distance = 0.0;  // rho_i, Eq. 7 from the fused confidence
  int observations = 0;
  int first_frame = -1, last_frame = -1;
  double position_spread_m = 0.0;  // weighted RMS horizontal distance of the feet from the mean
  bool height_measured = false;
  // "parallax" (fitted over views from several positions), "oblique views" (each view's far box
  // end), or "class default".
  std::string height_source = "class default";
  ObstacleUncertainty uncertainty;
};

class ObstacleFuser {
 public:
  // `terrain` (none: flat at each track's mean foot height): a building fitted from parallax
  // stands on the lowest ground under its footprint.
  explicit ObstacleFuser(FusionConfig cfg = {}, std::shared_ptr<const Terrain> terrain = nullptr);
  // One frame's observations (at most one per object, as a detector gives after NMS).
  void addFrame(const std::vector<LiftedObservation>& frame);
  // Tracks with at least min_observations, in order of first sighting, ids assigned in that order.
  std::vector<FusedObstacle> obstacles() const;
  std::size_t trackCount() const { return tracks_.size(); }

 private:
  struct Track {
    ObstacleClass cls = ObstacleClass::Tree;
    double w = 0;                 // sum of weights (confidences)
    Eigen::Vector2d sum_xy{0, 0};  // weighted sums
    double sum_xx = 0;            // weighted sum of |xy|^2, for the spread
    double sum_r = 0;
    double sum_z = 0;             // weighted foot height (the ground)
    double w_h_measured = 0, sum_h_measured = 0;
    double w_h_default = 0, sum_h_default = 0;
    std::vector<double> confidences;
    std::vector<LiftedObservation> members;  // for the final robust estimate
    std::vector<double> weights;
    std::vector<int> part_of;  // per member: the track of the larger building box it lay inside (-1: none)
    int first_frame = -1, last_frame = -1;
    double canopy_aspect = 1.0;
    // Buildings seen near nadir: the intersection of the views' ground boxes (the base lies in it).
    Eigen::AlignedBox2d ground_box;  // empty until such a view
    Eigen::Vector2d mean() const { return sum_xy / w; }
    double radius() const { return sum_r / w; }
    double height() const;
  };
  bool nearNadir(const LiftedObservation& o) const;  // its optical axis within parallax.max_off_nadir_deg of down
  static ObstacleUncertainty uncertaintyOf(const Track& tr, const std::vector<bool>& keep,
                                           const LiftedObservation& fused, const UncertaintyModel& u);
  FusionConfig cfg_;
  std::shared_ptr<const Terrain> terrain_;
  std::vector<Track> tracks_;
};

std::vector<gapf::Obstacle> planningObstacles(const std::vector<FusedObstacle>& fused);

}  // namespace gapf::mapping
