#pragma once
// The narrow query interfaces through which the planners see the world, split by concern:
// CollisionWorld (free space) and ThreatField (repulsion); World is both. Implementations are
// immutable after construction, so every method is const and safe to call from many threads.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/common/obstacle.hpp"

#include <vector>

namespace gapf::planning {

// One obstacle as seen from a query point.
struct NearObstacle {
  int index = -1;               // obstacle index in the world (or voxel key hash); stable per world
  double distance = 0.0;        // distance from the query point to the obstacle surface [m]
  Vec3 direction = Vec3::UnitZ();  // unit, from the closest surface point towards the query point
  ObstacleClass cls = ObstacleClass::Tree;
  double threat_distance = 1.0;  // rho_i (Eq. 7)
};

// Collision queries: all that the sampling planners, post-processing and path checks need.
class CollisionWorld {
 public:
  virtual ~CollisionWorld() = default;

  // Axis-aligned planning volume; points outside are never free.
  virtual Aabb bounds() const = 0;

  // True when p_W is inside the bounds and every obstacle surface is more than `radius` away.
  virtual bool isFree(const Vec3& p_W, double radius) const = 0;

  // True when every point of the segment a-b is free with `radius` (exact for primitives,
  // conservative at voxel resolution for voxel worlds).
  virtual bool isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const = 0;

  // Distance from p_W to the nearest obstacle surface (+infinity in an empty world).
  virtual double clearance(const Vec3& p_W) const = 0;
};

// The potential field's threat queries (Eq. 7-8): which obstacles repel at p_W.
class ThreatField {
 public:
  virtual ~ThreatField() = default;

  // Appends to `out` (after clearing it) the obstacles within `range` of p_W that repel there.
  // Primitive worlds report every obstacle whose surface is within `range`, one entry per
  // obstacle. Voxel worlds report at most ONE entry, the nearest occupied voxel (if within
  // `range`): a map is a surface of voxels, and summing one repulsion per voxel would make the
  // force grow with the resolution (planning/README-voxel.md "nearObstacles"). Callers must not
  // assume more than one entry per obstacle or per direction.
  // `out` is caller-owned so that hot loops reuse its capacity.
  virtual void nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const = 0;

  // The largest threat distance of any obstacle: the range beyond which no obstacle repels.
  virtual double maxThreatDistance() const = 0;
};

// Both: what the potential-field planners (APF, IAPF, IRRT, G-APF) and PlanningProblem take.
class World : public CollisionWorld, public ThreatField {};

}  // namespace gapf::planning
