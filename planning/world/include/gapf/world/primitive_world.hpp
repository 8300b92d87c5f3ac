#pragma once
// A world of primitive obstacles (spheres, vertical columns, boxes) behind a bounding-volume
// hierarchy, so that point, segment and near-obstacle queries cost about O(log n + k).
#include "gapf/common/obstacle_class.hpp"
#include "gapf/world/world.hpp"

#include <cstdint>
#include <vector>

namespace gapf::world {

class PrimitiveWorld final : public World {
 public:
  // Throws std::invalid_argument for a malformed obstacle or empty bounds.
  PrimitiveWorld(const Aabb& bounds, std::vector<Obstacle> obstacles, const ThreatConfig& threat = {});

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  // rho_i of obstacle i (Eq. 7).
  double threatDistanceOf(int i) const { return rho_[static_cast<size_t>(i)]; }

  Aabb bounds() const override { return bounds_; }
  bool isFree(const Vec3& p_W, double radius) const override;
  bool isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const override;
  double clearance(const Vec3& p_W) const override;
  // The index of an obstacle within `radius` of the segment, or -1 if none is (the bounds are not
  // tested: isSegmentFree is both).
  int blockingObstacle(const Vec3& a_W, const Vec3& b_W, double radius) const;
  // The blocker's margin: radius minus the distance from one point of the segment (the nearest
  // to its centre, a column: to its axis) to it, an upper bound of the segment's distance.
  SegmentBlock segmentBlocker(const Vec3& a_W, const Vec3& b_W, double radius) const override;
  // Exact: per pieces of <= 2 m, the obstacles that could lower `bound` (nearObstacles) and their
  // exact segment distances (segment_distance.hpp); `spacing` is unused.
  double segmentClearance(const Vec3& a_W, const Vec3& b_W, double bound, double spacing) const override;
  // The obstacles within reach + radius of p_W; each segment is then decided against them alone
  // (segmentWithin), inside the bounds.
  void gatherNear(const Vec3& p_W, double reach, double radius, NearSet& near) const override;
  bool isSegmentFreeNear(const NearSet& near, const Vec3& a_W, const Vec3& b_W, double radius) const override;

  void nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const override;
  double maxThreatDistance() const override { return max_rho_; }
  bool exactNearSet() const override { return true; }
  NearObstacle nearObstacle(int index, const Vec3& p_W) const override;

 private:
  struct Node {
    Aabb box;
    int left = -1, right = -1;  // children; -1 for a leaf
    int begin = 0, end = 0;     // leaf: range in order_
  };
  int build(int begin, int end);
  void buildNearGrid();
  // The obstacles (indices, ascending) that can be within kNearGridRange of a point in `p`'s
  // cell, or nullptr where the grid does not answer (no grid, outside it, a crowded cell).
  const int* nearCell(const Vec3& p, int& count) const;
  bool segmentHitsObstacle(const Obstacle& o, const Vec3& a, const Vec3& b, double radius) const;

  Aabb bounds_;
  std::vector<Obstacle> obstacles_;
  std::vector<double> rho_;
  double max_rho_ = 0.0;
  std::vector<Node> nodes_;
  std::vector<int> order_;  // obstacle indices, grouped by leaf
  std::vector<Aabb> leaf_boxes_;  // bounds of obstacle order_[k] at k (the segment test's filter)
  // Short-range near queries (the potential's, at max threat distance + safety radius) through a
  // uniform grid over the bounds: each cell lists every obstacle whose bounding box, grown by
  // near_grid_range_, meets the cell, so one lookup replaces the BVH descent. Empty where the grid
  // would cost too much memory; answers are the BVH's either way (planning/README.md).
  double near_grid_range_ = 0.0;   // queries up to this range use the grid
  double cell_ = 0.0;              // [m] cell edge
  Eigen::Vector3i cells_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> cell_begin_;  // CSR offsets into cell_obstacles_, one per cell + 1
  std::vector<int> cell_obstacles_;
  std::vector<Aabb> boxes_;  // bounds of obstacle i at i
};

}  // namespace gapf::world
