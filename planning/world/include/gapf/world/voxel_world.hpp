#pragma once
// A World made of voxels: sparse 8^3 bricks of occupied voxels (unknown = free, the OctoMap
// lattice; saved and loaded as an OctoMap tree) with a class and a confidence per occupied voxel,
// and DynamicEDT3D distances per tile, built on demand, so kilometre boxes fit in memory.
// planning/README-voxel.md documents every choice; the short version:
//
//  * Voxel i covers [i, i+1) * resolution on each axis (the OctoMap lattice), centre
//    (i + 0.5) * resolution. The obstacle set is the union of the occupied voxels' closed cubes.
//  * clearance() is the exact Euclidean distance from p_W to that union (to the cubes' surfaces,
//    the paper's d(X, X_t) to the obstacle's extent), up to horizon(); beyond it +infinity.
//    Inside an occupied voxel it is negative: minus the distance to the nearest free voxel
//    (capped at -horizon()). The EDT (centre-to-centre distances of its cells) only narrows the
//    exact search and answers "nothing within the horizon", so its discretisation error never shows.
//  * nearObstacles() reports at most ONE NearObstacle: the nearest occupied voxel (its class,
//    confidence and Eq. 7 threat distance). It is the voxel analogue of the primitive world's
//    per-obstacle list, where each voxel is an obstacle and only the nearest one repels.
//  * isFree() is exact; isSegmentFree() is conservative: true means every point of the segment is
//    more than `radius` from every voxel; false means some point is within radius + resolution/8.
//  * Thread-safety: the voxels are immutable after construction; every query is const. A tile of
//    the distance field is built once, under std::call_once, by the first query that needs it;
//    DynamicEDT3D's getters are const array reads. Many threads may query at once.
//  * Memory: 2 bytes per voxel of the bricks that hold an obstacle surface (a brick all inside one
//    obstacle is shared), plus ~25 bytes per distance-field cell of the tiles built.
#include "gapf/common/input_error.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/world/world.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace gapf::world {

struct MovingAiMap;

struct VoxelWorldConfig {
  double resolution = 1.0;    // metres per voxel (Moving AI maps: 1 voxel = resolution m); .bt: the file's wins
  // Distance horizon [m]: clearance() is exact up to max(max_distance, maxThreatDistance()) and
  // +infinity beyond; nearObstacles() never reports beyond it.
  double max_distance = 5.0;
  ThreatConfig threat{};      // Eq. 7
  ObstacleClass default_class = ObstacleClass::Building;  // voxels that carry none (Moving AI, plain .bt)
  double default_confidence = 1.0;
  // ours: refuse worlds that store more voxel cells than this (2 bytes each; only 8^3 bricks that
  // hold both free and occupied voxels are stored cell by cell).
  std::size_t max_cells = 512'000'000;
  // ours: build the distance field (DynamicEDT3D) with the world. Off, it is built on the first
  // query that needs it, so a world made only to be saved (gapf run's map.bt) never pays for it.
  // Tiled worlds (grids over 64 M voxels) always build their tiles on demand.
  bool eager_distance_field = true;
  // ours: distance-field cell edge in voxels (1, 2, 4, 8), or 0 = auto: 1 for grids up to 64 M
  // voxels (one field over the grid), else the largest power of two with a cell <= 1.6 m.
  int distance_cell_voxels = 0;
  // ours: grids of up to this many voxels keep one distance field over the grid; larger grids are
  // tiled (tests lower it to exercise the tiles on small worlds).
  double single_field_cells = 64.0e6;

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

// One occupied voxel.
struct VoxelInfo {
  Eigen::Vector3i index = Eigen::Vector3i::Zero();  // integer voxel index (Moving AI: x y z)
  ObstacleClass cls = ObstacleClass::Building;
  double confidence = 1.0;
  double threat_distance = 1.0;  // rho (Eq. 7)
};

class VoxelWorld final : public World {
 public:
  // A Moving AI .3dmap: bounds [0, X*res] x [0, Y*res] x [0, Z*res]; listed voxels occupied with
  // the default class/confidence. Outside the bounds is blocked (isFree == false).
  static VoxelWorld fromMovingAi(const std::filesystem::path& map3d, const VoxelWorldConfig& config = {});
  static VoxelWorld fromMovingAiMap(const MovingAiMap& map, const VoxelWorldConfig& config = {});

  // An OctoMap binary tree (.bt): occupied leaves become occupied voxels, free and unknown space is
  // free. Resolution from the file. If the sidecar sidecarPath(bt) written by saveBt() exists, it
  // restores the bounds and each voxel's class/confidence (a .bt stores occupancy only); otherwise
  // bounds = the tree's metric bounding box and every voxel gets the default class/confidence.
  // A missing or unreadable file, a malformed or stale sidecar throw gapf::InputError naming the
  // file (and the sidecar's line).
  static VoxelWorld fromBt(const std::filesystem::path& bt, const VoxelWorldConfig& config = {});

  // Rasterises primitives: a voxel is occupied iff the obstacle's interior meets the voxel's cube
  // (exact sphere/cylinder/box vs cube tests), so the voxel union contains every obstacle and
  // voxel clearance <= primitive clearance <= voxel clearance + sqrt(3) * resolution. A voxel met
  // by several obstacles keeps the class/confidence with the largest threat distance (Eq. 7).
  // Parts of obstacles outside the grid that covers `bounds` are dropped.
  static VoxelWorld fromObstacles(const std::vector<Obstacle>& obstacles, const Aabb& bounds,
                                  const VoxelWorldConfig& config = {});

  // Occupied voxel indices with the default class/confidence.
  static VoxelWorld fromVoxels(const std::vector<Eigen::Vector3i>& occupied, const Aabb& bounds,
                               const VoxelWorldConfig& config = {});

  VoxelWorld(VoxelWorld&&) noexcept;
  VoxelWorld& operator=(VoxelWorld&&) noexcept;
  VoxelWorld(const VoxelWorld&) = delete;
  VoxelWorld& operator=(const VoxelWorld&) = delete;
  ~VoxelWorld() override;

  // Writes the OctoMap binary tree atomically, then the class sidecar (sidecarPath) atomically.
  void saveBt(const std::filesystem::path& bt) const;
  // "<bt>.classes": text, resolution, bounds, class palette and per-voxel exceptions.
  static std::filesystem::path sidecarPath(const std::filesystem::path& bt);

  // World interface.
  Aabb bounds() const override;
  bool isFree(const Vec3& p_W, double radius) const override;
  bool isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const override;
  double clearance(const Vec3& p_W) const override;
  void nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const override;
  double maxThreatDistance() const override;  // max rho over the (class, confidence) pairs present; 0 if empty

  std::size_t occupiedVoxelCount() const;
  std::vector<Eigen::Vector3i> occupiedVoxels() const;  // sorted by x, then y, then z

  double resolution() const;
  double horizon() const;  // [m] distances beyond this are +infinity
  const VoxelWorldConfig& config() const;
  Eigen::Vector3i voxelIndex(const Vec3& p_W) const;          // floor(p / resolution)
  Vec3 voxelCentre(const Eigen::Vector3i& index) const;       // (i + 0.5) * resolution
  bool isOccupied(const Eigen::Vector3i& index) const;
  std::optional<VoxelInfo> voxel(const Eigen::Vector3i& index) const;  // std::nullopt when free
  std::optional<VoxelInfo> voxelAt(const Vec3& p_W) const;             // the voxel containing p_W
  // The nearest occupied voxel whose surface is within `range` (capped at horizon()).
  std::optional<NearObstacle> nearestObstacle(const Vec3& p_W, double range) const;
  // DynamicEDT3D's raw value at p_W's field cell: distance between its centre and the nearest
  // occupied field cell's centre [m] (cells are voxels unless distanceCellSize() is larger), or
  // +infinity beyond the EDT's own horizon or outside the grid (diagnostics).
  double edtDistance(const Vec3& p_W) const;

  // Memory diagnostics (benchmarks): voxel cells stored in mixed bricks; distance-field cells and
  // tiles built so far; the field's cell edge [m].
  std::size_t storedBrickCells() const;
  std::size_t distanceFieldCells() const;
  std::size_t distanceTilesBuilt() const;
  double distanceCellSize() const;

 struct Impl;  // opaque (OctoMap and DynamicEDT3D stay out of this header; planning/world/src/voxel_world_impl.hpp)

 private:
  explicit VoxelWorld(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gapf::world
