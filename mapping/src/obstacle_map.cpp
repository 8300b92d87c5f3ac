#include "gapf/mapping/obstacle_map.hpp"

#include "gapf/common/log.hpp"
#include "gapf/world/voxel_world.hpp"
#include "octomap_chatter.hpp"

#include <stdexcept>

namespace gapf::mapping {

ObstacleMapper::ObstacleMapper(const CameraIntrinsics& k, const LiftConfig& lift, const FusionConfig& fusion,
                               std::shared_ptr<const Terrain> terrain)
    : k_(k), lift_(lift), terrain_(terrain ? std::move(terrain) : std::make_shared<FlatTerrain>(lift.ground_z)),
      lifter_(k, lift, terrain_), fuser_(fusion, terrain_) {}

std::vector<FusedObstacle> ObstacleMapper::obstacles() const {
  std::vector<FusedObstacle> out = fuser_.obstacles();
  if (terrain_->isFlat()) return out;
  for (FusedObstacle& f : out) {
    gapf::Obstacle& o = f.obstacle;
    if (o.shape == gapf::Shape::Sphere) continue;  // a crown: its trunk is not part of the shape
    const double r = o.shape == gapf::Shape::Box ? 0.0 : o.radius;
    const Eigen::Vector2d hw = o.shape == gapf::Shape::Box ? Eigen::Vector2d(o.half_extents.head<2>()) : Eigen::Vector2d(r, r);
    const Eigen::Vector2d c = o.p_W.head<2>();
    const auto low = lowestGroundUnder(*terrain_, c - hw, c + hw);
    if (o.shape == gapf::Shape::Box) {
      const double bottom = o.p_W.z() - o.half_extents.z(), top = o.p_W.z() + o.half_extents.z();
      if (!low || *low >= bottom) continue;
      o.half_extents.z() = 0.5 * (top - *low);
      o.p_W.z() = 0.5 * (top + *low);
    } else {  // column: p_W is its base
      if (!low || *low >= o.p_W.z()) continue;
      o.height += o.p_W.z() - *low;
      o.p_W.z() = *low;
    }
  }
  return out;
}

namespace {
bool sameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy &&
         a.distortion == b.distortion;
}
}  // namespace

FrameLiftStats ObstacleMapper::addFrame(int frame_index, const Transform& T_W_C,
                                        const std::vector<Detection2D>& detections) {
  return addLifted(lifter_, frame_index, T_W_C, detections);
}

FrameLiftStats ObstacleMapper::addFrame(int frame_index, const CameraIntrinsics& k, const Transform& T_W_C,
                                        const std::vector<Detection2D>& detections) {
  if (sameCamera(k, k_)) return addLifted(lifter_, frame_index, T_W_C, detections);
  for (const auto& [camera, lifter] : other_lifters_)
    if (sameCamera(k, camera)) return addLifted(lifter, frame_index, T_W_C, detections);
  other_lifters_.emplace_back(k, Lifter(k, lift_, terrain_));
  return addLifted(other_lifters_.back().second, frame_index, T_W_C, detections);
}

FrameLiftStats ObstacleMapper::addLifted(const Lifter& lifter, int frame_index, const Transform& T_W_C,
                                         const std::vector<Detection2D>& detections) {
  FrameLiftStats s;
  s.detections = static_cast<int>(detections.size());
  std::vector<LiftedObservation> lifted;
  lifted.reserve(detections.size());
  for (const auto& d : detections) {
    LiftResult r = lifter.lift(d, T_W_C, frame_index);
    if (r.observation) {
      lifted.push_back(*r.observation);
    } else {
      ++rejections_[r.rejected];
      s.rejected.push_back(std::move(r.rejected));
    }
  }
  s.lifted = static_cast<int>(lifted.size());
  fuser_.addFrame(lifted);
  ++frames_;
  return s;
}

gapf::Aabb mapBounds(const std::vector<gapf::Obstacle>& obstacles, const std::vector<Vec3>& points,
                         double margin_m, double ground_z) {
  gapf::Aabb box{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
  auto add = [&](const Vec3& p) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  };
  for (const auto& o : obstacles) {
    const auto b = o.bounds();
    add(b.min);
    add(b.max);
  }
  for (const auto& p : points) add(p);
  if (obstacles.empty() && points.empty()) box = {Vec3::Zero(), Vec3::Zero()};
  box = box.inflated(margin_m);
  box.min.z() = ground_z;
  box.max.z() = std::max(box.max.z(), ground_z + margin_m);
  return box;
}

void writeObstacleMap(const std::vector<gapf::Obstacle>& obstacles, const gapf::Aabb& bounds,
                      const std::filesystem::path& bt, double resolution_m, const ThreatConfig& threat) {
  world::VoxelWorldConfig cfg;
  cfg.resolution = resolution_m;
  cfg.threat = threat;
  cfg.eager_distance_field = false;  // only saved here: no distance queries, no field
  cfg.validate();
  const auto world = world::VoxelWorld::fromObstacles(obstacles, bounds, cfg);
  {
    const detail::OctomapChatter chatter;  // OctoMap's " done." goes to the debug log
    world.saveBt(bt);
  }
  log::info("map: {} obstacles -> {} occupied voxels at {} m in {}", obstacles.size(),
            world.occupiedVoxelCount(), resolution_m, bt.string());
}

}  // namespace gapf::mapping
