#pragma once
// The per-sequence mapping loop in one object (lift every kept detection of a frame, fuse across
// frames), and the OctoMap output (map.bt through world::VoxelWorld).
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/common/obstacle.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace gapf::mapping {

struct FrameLiftStats {
  int detections = 0;
  int lifted = 0;
  std::vector<std::string> rejected;  // one reason per rejected detection
};

class ObstacleMapper {
 public:
  // `terrain`: the ground the lifters' foot rays meet (terrain.hpp); none: flat at lift.ground_z.
  ObstacleMapper(const CameraIntrinsics& k, const LiftConfig& lift = {}, const FusionConfig& fusion = {},
                 std::shared_ptr<const Terrain> terrain = nullptr);
  // Lifts the frame's detections with its camera pose and fuses them. Frames in any order, but
  // the same order gives the same result.
  FrameLiftStats addFrame(int frame_index, const Transform& T_W_C, const std::vector<Detection2D>& detections);
  // The same through another camera than the constructor's (photos of several cameras in one
  // folder: each frame its own intrinsics; a lifter is kept per distinct camera).
  FrameLiftStats addFrame(int frame_index, const CameraIntrinsics& k, const Transform& T_W_C,
                          const std::vector<Detection2D>& detections);
  // The fused obstacles. Over terrain that is not flat, each box and column reaches down to the
  // lowest ground under its footprint (on a slope its foot's ground is not the lowest).
  std::vector<FusedObstacle> obstacles() const;
  int framesAdded() const { return frames_; }
  // Rejection reasons over all frames, with counts (for reports).
  const std::map<std::string, int>& rejections() const { return rejections_; }

 private:
  FrameLiftStats addLifted(const Lifter& lifter, int frame_index, const Transform& T_W_C,
                           const std::vector<Detection2D>& detections);
  CameraIntrinsics k_;
  LiftConfig lift_;
  std::shared_ptr<const Terrain> terrain_;
  Lifter lifter_;
  std::vector<std::pair<CameraIntrinsics, Lifter>> other_lifters_;
  ObstacleFuser fuser_;
  int frames_ = 0;
  std::map<std::string, int> rejections_;
};

// The box that holds the obstacles and the given points (camera positions, start, goal), grown by
// `margin_m` on every side; z starts at `ground_z`.
gapf::Aabb mapBounds(const std::vector<gapf::Obstacle>& obstacles, const std::vector<Vec3>& points,
                         double margin_m = 5.0, double ground_z = 0.0);

// Rasterises the obstacles into an OctoMap (world::VoxelWorld::fromObstacles: every voxel the
// obstacles touch is occupied, with its class and confidence) and writes `bt` atomically, plus the
// VoxelWorld class sidecar next to it. Sparse: only 8^3 bricks an obstacle meets are stored, a brick
// inside one becomes a single OctoMap node, and no distance field is built, so a kilometre box
// costs what its obstacles do. Throws gapf::OutputError naming the path when it cannot be written.
void writeObstacleMap(const std::vector<gapf::Obstacle>& obstacles, const gapf::Aabb& bounds,
                      const std::filesystem::path& bt, double resolution_m = 0.2,
                      const ThreatConfig& threat = {});

}  // namespace gapf::mapping
