#pragma once
// The narrow query interfaces through which the planners see the world, split by concern:
// CollisionWorld (free space) and ThreatField (repulsion); World is both. Implementations are
// immutable after construction, so every method is const and safe to call from many threads.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/common/obstacle.hpp"

#include <vector>

namespace gapf::world {

// One obstacle as seen from a query point.
struct NearObstacle {
  int index = -1;               // obstacle index in the world (or voxel key hash); stable per world
  double distance = 0.0;        // distance from the query point to the obstacle surface [m]
  Vec3 direction = Vec3::UnitZ();  // unit, from the closest surface point towards the query point
  ObstacleClass cls = ObstacleClass::Tree;
  double threat_distance = 1.0;  // rho_i (Eq. 7)
};

// segmentBlocker's answer.
struct SegmentBlock {
  bool blocked = false;
  double stays_blocked_within = 0.0;  // [m] ends moved by less than this keep it blocked (0: unknown)
};

// What gatherNear collects for isSegmentFreeNear (caller-owned, so that loops reuse its capacity).
struct NearSet {
  std::vector<NearObstacle> obstacles;
  bool gathered = false;       // false: the world gathered nothing; isSegmentFreeNear asks isSegmentFree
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

  // The exact segment queries. Each has a default built on the queries above, correct for every
  // world; a world that can answer better (PrimitiveWorld: exact, and cheaper) overrides it.

  // Whether segment a-b is blocked with `radius` (!isSegmentFree), and how far either end may
  // move while it certainly stays blocked, so that a caller testing nearby segments can skip
  // them (1-Lipschitz distance: a point of the segment at d < radius from an obstacle keeps it
  // blocked for every end moved by less than radius - d). The default: 0, no such margin.
  virtual SegmentBlock segmentBlocker(const Vec3& a_W, const Vec3& b_W, double radius) const;

  // min(bound, the smallest clearance() over the segment a-b, its end b included), where `bound`
  // lets a caller that takes a running minimum skip what cannot lower it (pass the minimum so
  // far; +infinity for the segment alone). The default samples every <= `spacing` metres,
  // skipping ahead where the clearance proves no lower value can be (sphere tracing), so it is
  // at most about spacing / 2 above the true minimum; PrimitiveWorld's is exact to
  // kSegmentDistanceTolerance (segment_distance.hpp) and ignores `spacing`.
  virtual double segmentClearance(const Vec3& a_W, const Vec3& b_W, double bound, double spacing) const;

  // Many short segments near one point (path relaxation's trial moves): gatherNear(p, reach)
  // collects what segments within `reach` of p can meet, and isSegmentFreeNear answers
  // isSegmentFree for such a segment from it. The default gathers nothing and asks
  // isSegmentFree; PrimitiveWorld gathers the few obstacles within reach + radius once, so each
  // answer skips the hierarchy. The answers are isSegmentFree's either way.
  virtual void gatherNear(const Vec3& p_W, double reach, double radius, NearSet& near) const;
  virtual bool isSegmentFreeNear(const NearSet& near, const Vec3& a_W, const Vec3& b_W, double radius) const;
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

  // True when nearObstacles lists EVERY obstacle within range, one entry each, with its exact
  // surface distance and a stable index, and nearObstacle(index, p) answers for those indices:
  // then a caller may query a superset once and re-measure its members at nearby points (the
  // IAPF walker), and a step shorter than the listed clearance needs no segment check.
  // The default (and VoxelWorld, whose near set is one voxel from a bounded distance field): false.
  virtual bool exactNearSet() const { return false; }
  // Obstacle `index` (from nearObstacles) as seen from p_W. Only where exactNearSet(); the
  // default throws std::logic_error.
  virtual NearObstacle nearObstacle(int index, const Vec3& p_W) const;
};

// Both, for worlds that implement both (PrimitiveWorld, VoxelWorld). Planners take the two
// interfaces separately (gapf::planning::PlanningProblem).
class World : public CollisionWorld, public ThreatField {};

}  // namespace gapf::world
