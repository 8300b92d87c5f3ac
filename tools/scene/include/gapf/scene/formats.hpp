#pragma once
// Text formats written by gapf-render (documented in tools/scene/README.md): YOLO label lines,
// ground-truth JSON, pose lines, camera JSON and DJI-style SRT telemetry blocks.
#include "gapf/common/camera.hpp"
#include "gapf/scene/render.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gapf::scene {

// YOLO class index: 0 tree, 1 pole, 2 sign, 3 building (= ObstacleClass).
inline int yoloClass(ObstacleClass c) { return static_cast<int>(c); }

// One "cls cx cy w h" line per box, normalised to the image size, boxes clipped to the image.
std::string yoloLabels(const std::vector<GtBox>& boxes, int width, int height);

nlohmann::json boxToJson(const GtBox& b);
nlohmann::json cameraToJson(const CameraIntrinsics& K);
CameraIntrinsics cameraFromJson(const nlohmann::json& j, const std::string& source = "camera");

// obstacles.json, a sequence's ground truth: the world's obstacles as planning primitives
// (toObstacles), {id, shape, cls, confidence, p, radius | half_extents, height (columns)}.
nlohmann::json truthObstaclesToJson(const std::vector<gapf::Obstacle>& obstacles);
// Reads that array (or an object holding it under "obstacles"): the one reader of the format, for
// the tests that score against the truth. Throws std::invalid_argument naming `source`.
std::vector<gapf::Obstacle> truthObstaclesFromJson(const nlohmann::json& j,
                                                       const std::string& source = "obstacles.json");

// Camera pose in the telemetry convention of camera.hpp.
struct PoseAngles {
  Vec3 p_W = Vec3::Zero();
  double heading_deg = 0.0, pitch_deg = -90.0, roll_deg = 0.0;
};

struct GeoPoint {
  double lat = 0.0, lon = 0.0, alt = 0.0;
};

// One DJI SRT block (Mavic 3 / Mini 3 style: [latitude: ..] [longitude: ..]
// [rel_alt: .. abs_alt: ..] [gb_yaw: .. gb_pitch: .. gb_roll: ..]).
std::string srtBlock(int index, double t0_s, double t1_s, const std::string& datetime,
                     const GeoPoint& geo, double rel_alt, const PoseAngles& pose, double focal_len_mm);

}  // namespace gapf::scene
