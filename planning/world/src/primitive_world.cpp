#include "gapf/world/primitive_world.hpp"

#include "gapf/world/segment_distance.hpp"
#include "golden_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace gapf::world {
namespace {

constexpr int kLeafSize = 4;
// Sphere tracing along a segment stops refining below this step: a collision thinner than this
// could be missed, which is far below any map's accuracy.
constexpr double kMinTraceStep = 1e-4;
// The near grid answers queries up to the largest threat distance plus this: the potential's
// range (threat distance + safety radius) and the walker's superset (one more metre), for safety
// radii up to 1 m.
constexpr double kNearGridPad = 2.0;
// Its size limits: cells, listed entries (4 bytes each), and the longest list a query walks
// before the BVH is the cheaper way (dense worlds; there the grid only answers sparse cells).
constexpr double kNearGridMaxCells = 65536.0;
constexpr std::size_t kNearGridMaxEntries = std::size_t{1} << 20;
constexpr int kNearGridCrowded = 48;

double squaredDistanceToBox(const Aabb& box, const Vec3& p) {
  const Vec3 d = (box.min - p).cwiseMax(p - box.max).cwiseMax(0.0);
  return d.squaredNorm();
}

Aabb merge(const Aabb& a, const Aabb& b) { return {a.min.cwiseMin(b.min), a.max.cwiseMax(b.max)}; }

// Depth-first over the bounding-volume hierarchy for the queries with one box filter: calls
// visit(k) for each leaf entry k whose box `touches` accepts, as do the boxes of all its
// ancestors, in the tree's order, until a visit returns true; returns whether one did.
// (clearance walks its own way: the nearer child first, under a shrinking bound.)
template <class Nodes, class Touches, class Visit>
bool anyInBvh(const Nodes& nodes, const std::vector<Aabb>& leaf_boxes, Touches&& touches, Visit&& visit) {
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const auto& n = nodes[static_cast<size_t>(stack[--top])];
    if (!touches(n.box)) continue;
    if (n.left < 0) {
      for (int k = n.begin; k < n.end; ++k)
        if (touches(leaf_boxes[static_cast<size_t>(k)]) && visit(k)) return true;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return false;
}

// A segment prepared once per query for the slab tests of every box it meets: the reciprocals of
// its direction replace a division per axis and box by a multiplication.
struct Segment {
  Vec3 a, d, inv;
  bool flat[3];
  Segment(const Vec3& a_, const Vec3& b_) : a(a_), d(b_ - a_) {
    for (int i = 0; i < 3; ++i) {
      flat[i] = std::abs(d[i]) < 1e-15;
      inv[i] = flat[i] ? 0.0 : 1.0 / d[i];
    }
  }
};

// Slab test: does the segment touch the box [lo - pad, hi + pad]? Only ever a filter in front of
// an exact test, so the multiplication's last-bit rounding is covered by a 1e-9 relative margin.
__attribute__((always_inline)) inline bool segmentTouchesBox(const Segment& s, const Vec3& lo, const Vec3& hi, double pad) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double l = lo[i] - pad, h = hi[i] + pad;
    if (s.flat[i]) {
      if (s.a[i] < l || s.a[i] > h) return false;
      continue;
    }
    double ta = (l - s.a[i]) * s.inv[i];
    double tb = (h - s.a[i]) * s.inv[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta - 1e-9);
    t1 = std::min(t1, tb + 1e-9);
    if (t0 > t1) return false;
  }
  return true;
}

// The parameter interval [t0, t1] of `s` inside the box [lo, hi] (the pads per axis), or false.
bool segmentBoxInterval(const Segment& s, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (s.flat[i]) {
      if (s.a[i] < lo[i] || s.a[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - s.a[i]) * s.inv[i];
    double tb = (hi[i] - s.a[i]) * s.inv[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Closed-form decisions for a segment against an obstacle grown by `radius`: +1 hit, 0 free,
// -1 undecided (the rounded rims and edges, left to the numeric test). Each answer is exact up to
// rounding: a point is within `radius` of a column if it is within radius + r of its axis at a
// height inside the column, or of a box if it is inside the box grown along one axis only.
int columnDecision(const Obstacle& o, const Segment& s, double radius) {
  const double rr = o.radius + radius;
  const double qx = s.a.x() - o.p_W.x(), qy = s.a.y() - o.p_W.y();
  const double A = s.d.x() * s.d.x() + s.d.y() * s.d.y();
  const double B = qx * s.d.x() + qy * s.d.y();
  const double C = qx * qx + qy * qy - rr * rr;
  double ta = 0.0, tb = 1.0;  // where the segment is within rr of the axis (t in [0, 1])
  if (A < 1e-24) {
    if (C > 0.0) return 0;
  } else {
    const double disc = B * B - A * C;
    if (disc < 0.0) return 0;
    const double sq = std::sqrt(disc);
    ta = std::max(0.0, (-B - sq) / A);
    tb = std::min(1.0, (-B + sq) / A);
    if (ta > tb) return 0;
  }
  const double za = s.a.z() + ta * s.d.z(), zb = s.a.z() + tb * s.d.z();
  const double zlo = std::min(za, zb), zhi = std::max(za, zb);
  const double z0 = o.p_W.z(), z1 = z0 + o.height;
  if (zhi >= z0 && zlo <= z1) return 1;
  if (zhi < z0 - radius || zlo > z1 + radius) return 0;
  return -1;
}

int boxDecision(const Obstacle& o, const Segment& s, double radius) {
  const Vec3 lo = o.p_W - o.half_extents, hi = o.p_W + o.half_extents;
  double t0, t1;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 l = lo, h = hi;
    l[axis] -= radius;
    h[axis] += radius;
    if (segmentBoxInterval(s, l, h, t0, t1)) return 1;
  }
  return -1;
}

// The obstacle (its position in order_) that blocked this thread's last segment query. Consecutive
// queries are coherent (a walker testing the line to the goal at every step, a shortcut scanning
// back from the end, extensions of one tree), so it is tried first: a segment it blocks needs no
// traversal. Only a hint: the answer is the exact test's either way.
thread_local struct {
  const void* world = nullptr;
  size_t k = 0;
} last_blocker;
// The same for clearance queries: the leaf slot of the obstacle nearest to the last query point.
thread_local struct {
  const PrimitiveWorld* world = nullptr;
  size_t k = 0;
} last_nearest;

}  // namespace

PrimitiveWorld::PrimitiveWorld(const Aabb& bounds, std::vector<Obstacle> obstacles, const ThreatConfig& threat)
    : bounds_(bounds), obstacles_(std::move(obstacles)) {
  if (!bounds_.min.allFinite() || !bounds_.max.allFinite() || !(bounds_.max.array() > bounds_.min.array()).all())
    throw std::invalid_argument("world bounds: max must exceed min on every axis");
  rho_.reserve(obstacles_.size());
  for (const Obstacle& o : obstacles_) {
    validate(o);
    rho_.push_back(threatDistance(o.cls, o.confidence, threat));
    max_rho_ = std::max(max_rho_, rho_.back());
  }
  order_.resize(obstacles_.size());
  std::iota(order_.begin(), order_.end(), 0);
  if (!obstacles_.empty()) {
    nodes_.reserve(2 * obstacles_.size() / kLeafSize + 2);
    build(0, static_cast<int>(order_.size()));
  }
  leaf_boxes_.reserve(order_.size());
  for (int i : order_) leaf_boxes_.push_back(obstacles_[static_cast<size_t>(i)].bounds());
  boxes_.reserve(obstacles_.size());
  for (const Obstacle& o : obstacles_) boxes_.push_back(o.bounds());
  buildNearGrid();
}

void PrimitiveWorld::buildNearGrid() {
  if (obstacles_.empty()) return;
  const double range = max_rho_ + kNearGridPad;
  const Vec3 extent = bounds_.max - bounds_.min;
  // Cells of half the range where that fits the cell budget, else as many as it allows.
  const double fit = std::cbrt(extent.prod() / kNearGridMaxCells);
  double cell = std::max(0.5 * range, fit);
  if (!std::isfinite(cell) || !(cell > 0.0)) return;
  Eigen::Vector3i n;
  // Flat boxes (a kilometre square, tens of metres high) round up past the budget: coarser cells.
  for (int attempt = 0;; ++attempt, cell *= 1.25) {
    if (attempt == 64) return;
    for (int i = 0; i < 3; ++i) n[i] = static_cast<int>(std::clamp(std::ceil(extent[i] / cell), 1.0, 2.0 * kNearGridMaxCells));
    if (static_cast<double>(n.x()) * n.y() * n.z() <= 2.0 * kNearGridMaxCells) break;
  }
  // The same floor-and-clamp for listing and for queries, so a point inside an obstacle's grown
  // box always lands in a cell that lists it.
  auto lohi = [&](const Aabb& grown, Eigen::Vector3i& lo, Eigen::Vector3i& hi) {
    for (int i = 0; i < 3; ++i) {
      const double a = std::floor((grown.min[i] - bounds_.min[i]) / cell);
      const double b = std::floor((grown.max[i] - bounds_.min[i]) / cell);
      lo[i] = static_cast<int>(std::clamp(a, 0.0, double(n[i] - 1)));
      hi[i] = static_cast<int>(std::clamp(b, 0.0, double(n[i] - 1)));
    }
  };
  const std::size_t total = static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()) * static_cast<std::size_t>(n.z());
  std::vector<std::uint32_t> count(total + 1, 0);
  std::size_t entries = 0;
  Eigen::Vector3i lo, hi;
  auto cellId = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * n.y() + y) * n.x() + x; };
  for (const Aabb& box : boxes_) {
    lohi(box.inflated(range), lo, hi);
    entries += static_cast<std::size_t>(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1);
    if (entries > kNearGridMaxEntries) return;  // too dense for the memory budget: BVH only
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) ++count[cellId(x, y, z) + 1];
  }
  for (std::size_t c = 0; c < total; ++c) count[c + 1] += count[c];
  cell_obstacles_.assign(entries, -1);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (size_t i = 0; i < boxes_.size(); ++i) {  // ascending index: every list comes out sorted
    lohi(boxes_[i].inflated(range), lo, hi);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) cell_obstacles_[fill[cellId(x, y, z)]++] = static_cast<int>(i);
  }
  cell_begin_ = std::move(count);
  cell_ = cell;
  cells_ = n;
  near_grid_range_ = range;
}

const int* PrimitiveWorld::nearCell(const Vec3& p, int& count) const {
  if (cells_.x() == 0 || !bounds_.contains(p)) return nullptr;
  std::size_t id = 0;
  for (int i = 2; i >= 0; --i) {
    const double c = std::clamp(std::floor((p[i] - bounds_.min[i]) / cell_), 0.0, double(cells_[i] - 1));
    id = id * static_cast<std::size_t>(cells_[i]) + static_cast<std::size_t>(c);
  }
  const std::uint32_t begin = cell_begin_[id], end = cell_begin_[id + 1];
  count = static_cast<int>(end - begin);
  if (count > kNearGridCrowded) return nullptr;
  return cell_obstacles_.data() + begin;
}

int PrimitiveWorld::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Aabb box = obstacles_[order_[begin]].bounds();
  Aabb centres{box.centre(), box.centre()};
  for (int i = begin + 1; i < end; ++i) {
    const Aabb b = obstacles_[order_[i]].bounds();
    box = merge(box, b);
    centres = merge(centres, Aabb{b.centre(), b.centre()});
  }
  nodes_[id].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  (centres.max - centres.min).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    return obstacles_[a].bounds().centre()[axis] < obstacles_[b].bounds().centre()[axis];
  });
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

void PrimitiveWorld::nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const {
  out.clear();
  if (nodes_.empty()) return;
  const double range2 = range * range;
  int listed = 0;
  const int* cell = range <= near_grid_range_ ? nearCell(p_W, listed) : nullptr;
  if (cell) {
    // The cell lists every candidate, in index order: the same tests as the BVH's leaves below.
    for (int k = 0; k < listed; ++k) {
      const int i = cell[k];
      if (squaredDistanceToBox(boxes_[static_cast<size_t>(i)], p_W) > range2) continue;
      const SurfaceDistance sd = surfaceDistance(obstacles_[static_cast<size_t>(i)], p_W);
      if (sd.distance <= range) out.push_back({i, sd.distance, sd.direction, obstacles_[i].cls, rho_[i]});
    }
    return;
  }
  // An obstacle is no nearer than its bounding box: the exact distance only where that is near.
  const auto in_range = [&](const Aabb& box) { return !(squaredDistanceToBox(box, p_W) > range2); };
  anyInBvh(nodes_, leaf_boxes_, in_range, [&](int k) {
    const int i = order_[k];
    const SurfaceDistance sd = surfaceDistance(obstacles_[i], p_W);
    if (sd.distance <= range) out.push_back({i, sd.distance, sd.direction, obstacles_[i].cls, rho_[i]});
    return false;
  });
  // Traversal order depends only on the tree, but sort anyway so callers see a canonical order.
  std::sort(out.begin(), out.end(), [](const NearObstacle& a, const NearObstacle& b) { return a.index < b.index; });
}

double PrimitiveWorld::clearance(const Vec3& p_W) const {
  double best = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  // Consecutive queries are coherent (a path sampled every few centimetres): the obstacle nearest
  // to the last point starts the bound, so the traversal prunes from the first box. The result is
  // the same minimum over the same exact distances; only the work to find it shrinks.
  size_t hint = leaf_boxes_.size();
  if (last_nearest.world == this && last_nearest.k < leaf_boxes_.size()) {
    hint = last_nearest.k;
    best = surfaceDistance(obstacles_[static_cast<size_t>(order_[hint])], p_W).distance;
  }
  size_t best_k = hint;
  // Each stack entry carries its box's squared distance, computed once when it is pushed.
  int stack[64];
  double stack_d2[64];
  int top = 0;
  stack_d2[top] = squaredDistanceToBox(nodes_[0].box, p_W);
  stack[top++] = 0;
  while (top > 0) {
    --top;
    const Node& n = nodes_[stack[top]];
    const double box_d2 = stack_d2[top];
    if (box_d2 > 0.0 && box_d2 >= best * best) continue;
    if (n.left < 0) {
      for (int k = n.begin; k < n.end; ++k) {
        if (static_cast<size_t>(k) == hint) continue;  // already counted
        const double d2 = squaredDistanceToBox(leaf_boxes_[static_cast<size_t>(k)], p_W);
        if (d2 > 0.0 && d2 >= best * best) continue;  // its box, hence the obstacle, is no nearer
        const double d = surfaceDistance(obstacles_[order_[k]], p_W).distance;
        if (d < best) {
          best = d;
          best_k = static_cast<size_t>(k);
        }
      }
    } else {
      // Visit the nearer child first (pushed last) so the bound tightens early.
      const double dl = squaredDistanceToBox(nodes_[n.left].box, p_W);
      const double dr = squaredDistanceToBox(nodes_[n.right].box, p_W);
      const bool left_nearer = dl <= dr;
      stack_d2[top] = left_nearer ? dr : dl;
      stack[top++] = left_nearer ? n.right : n.left;
      stack_d2[top] = left_nearer ? dl : dr;
      stack[top++] = left_nearer ? n.left : n.right;
    }
  }
  if (best_k < leaf_boxes_.size()) {
    last_nearest.world = this;
    last_nearest.k = best_k;
  }
  return best;
}

bool PrimitiveWorld::isFree(const Vec3& p_W, double radius) const {
  if (!bounds_.contains(p_W)) return false;
  if (nodes_.empty()) return true;
  const double r2 = radius * radius;
  const auto within_radius = [&](const Aabb& box) { return !(squaredDistanceToBox(box, p_W) > r2); };
  return !anyInBvh(nodes_, leaf_boxes_, within_radius,
                   [&](int k) { return surfaceDistance(obstacles_[order_[k]], p_W).distance <= radius; });
}

bool PrimitiveWorld::segmentHitsObstacle(const Obstacle& o, const Vec3& a, const Vec3& b, double radius) const {
  const double length = (b - a).norm();
  if (length < 1e-12) return surfaceDistance(o, a).distance <= radius;
  const Vec3 dir = (b - a) / length;
  if (o.shape == Shape::Sphere) {
    // Closed form: distance from the centre to the segment, compared squared (no square root).
    const double t = std::clamp((o.p_W - a).dot(dir), 0.0, length);
    const double rr = o.radius + radius;
    return (a + t * dir - o.p_W).squaredNorm() <= rr * rr;
  }
  const Segment seg(a, b);
  const int decided = o.shape == Shape::Column ? columnDecision(o, seg, radius) : boxDecision(o, seg, radius);
  if (decided >= 0) return decided == 1;
  // Sphere tracing: the signed distance is 1-Lipschitz, so stepping by (d - radius) never jumps
  // over a point closer than `radius`.
  auto f = [&](double t) { return surfaceDistance(o, a + t * dir).distance; };
  double t = 0.0;
  for (int step = 0; step < 12; ++step) {
    const double d = f(t);
    if (d <= radius) return true;
    if (t >= length) return false;
    t = std::min(length, t + std::max(d - radius, kMinTraceStep));
  }
  // Still undecided: a segment grazing the obstacle (a shortcut tangent to it), where tracing
  // would crawl. The distance to a convex solid is convex along a line, so a golden-section search
  // over the rest [t, length] brackets its minimum; with bracket width w around the best point,
  // min >= f(best) - w (1-Lipschitz), which decides exactly: hit once f(best) <= radius, free once
  // f(best) - w > radius.
  // No tolerance stop: only the decision or the iteration cap ends it (a bracket of width 0
  // decides).
  const detail::GoldenSearch r =
      detail::goldenSection(f, t, length, 1.0, radius, -std::numeric_limits<double>::infinity(), 200);
  if (r.decision >= 0) return r.decision == 1;
  return std::min({r.value, f(r.lo), f(r.hi)}) <= radius + kMinTraceStep;  // touching within 0.1 mm
}

bool PrimitiveWorld::isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
  // The bounds are convex: both ends inside means the whole segment is.
  if (!bounds_.contains(a_W) || !bounds_.contains(b_W)) return false;
  return blockingObstacle(a_W, b_W, radius) < 0;
}

int PrimitiveWorld::blockingObstacle(const Vec3& a_W, const Vec3& b_W, double radius) const {
  if (nodes_.empty()) return -1;
  const Segment seg(a_W, b_W);
  if (last_blocker.world == this && last_blocker.k < leaf_boxes_.size()) {
    const Aabb& box = leaf_boxes_[last_blocker.k];
    const int i = order_[last_blocker.k];
    if (segmentTouchesBox(seg, box.min, box.max, radius) && segmentHitsObstacle(obstacles_[static_cast<size_t>(i)], a_W, b_W, radius))
      return i;
  }
  const auto touches = [&](const Aabb& box) { return segmentTouchesBox(seg, box.min, box.max, radius); };
  int blocker = -1;
  anyInBvh(nodes_, leaf_boxes_, touches, [&](int k) {
    if (!segmentHitsObstacle(obstacles_[order_[k]], a_W, b_W, radius)) return false;
    last_blocker.world = this;
    last_blocker.k = static_cast<size_t>(k);
    blocker = order_[k];
    return true;
  });
  return blocker;
}

SegmentBlock PrimitiveWorld::segmentBlocker(const Vec3& a_W, const Vec3& b_W, double radius) const {
  if (!bounds_.contains(a_W) || !bounds_.contains(b_W)) return {true, 0.0};
  const int o = blockingObstacle(a_W, b_W, radius);
  if (o < 0) return {false, 0.0};
  // Any point of the segment bounds its distance to the blocker from above, which is all the
  // margin needs: the point nearest to its centre (a column: to its axis) is a cheap, good one.
  const Obstacle& blocker = obstacles_[static_cast<size_t>(o)];
  const Vec3 seg = b_W - a_W;
  Vec3 to_centre = blocker.p_W - a_W;
  Vec3 dir = seg;
  if (blocker.shape == Shape::Column) to_centre.z() = dir.z() = 0.0;
  const double dd = dir.squaredNorm();
  const double t = dd > 0.0 ? std::clamp(to_centre.dot(dir) / dd, 0.0, 1.0) : 0.0;
  const double d = surfaceDistance(blocker, a_W + t * seg).distance;
  return {true, radius - d - 1e-9};
}

double PrimitiveWorld::segmentClearance(const Vec3& a_W, const Vec3& b_W, double bound, double /*spacing*/) const {
  double best = bound;
  if (obstacles_.empty()) return best;
  const double length = (b_W - a_W).norm();
  if (!(length > 0.0)) return best;
  // Pieces of at most this length [m]: a piece's candidates are the obstacles within best + half
  // its length of its midpoint (no nearer point on it than that), so short pieces see few.
  constexpr double kPiece = 2.0;
  const double count = std::ceil(length / kPiece);
  const int pieces = count >= 1e4 ? 10000 : std::max(1, static_cast<int>(count));
  std::vector<NearObstacle> near;
  for (int k = 0; k < pieces; ++k) {
    const Vec3 pa = k == 0 ? a_W : Vec3(a_W + (b_W - a_W) * (double(k) / pieces));
    const Vec3 pb = k + 1 == pieces ? b_W : Vec3(a_W + (b_W - a_W) * (double(k + 1) / pieces));
    const Vec3 mid = 0.5 * (pa + pb);
    const double half = 0.5 * (pb - pa).norm();
    nearObstacles(mid, best + half, near);
    for (const NearObstacle& e : near) {
      if (e.distance - half >= best) continue;  // no point of the piece is nearer than best
      best = std::min(best, segmentSurfaceDistance(obstacles_[static_cast<size_t>(e.index)], pa, pb));
    }
  }
  return best;
}

void PrimitiveWorld::gatherNear(const Vec3& p_W, double reach, double radius, NearSet& near) const {
  // Every obstacle that a segment within `reach` of p_W can come within `radius` of is within
  // reach + radius of p_W (triangle inequality).
  nearObstacles(p_W, reach + radius, near.obstacles);
  near.gathered = true;
}

bool PrimitiveWorld::isSegmentFreeNear(const NearSet& near, const Vec3& a_W, const Vec3& b_W, double radius) const {
  if (!near.gathered) return isSegmentFree(a_W, b_W, radius);
  if (!bounds_.contains(a_W) || !bounds_.contains(b_W)) return false;
  for (const NearObstacle& e : near.obstacles)
    if (segmentWithin(obstacles_[static_cast<size_t>(e.index)], a_W, b_W, radius)) return false;
  return true;
}

NearObstacle PrimitiveWorld::nearObstacle(int index, const Vec3& p_W) const {
  const Obstacle& o = obstacles_.at(static_cast<size_t>(index));
  const SurfaceDistance sd = surfaceDistance(o, p_W);
  return {index, sd.distance, sd.direction, o.cls, rho_[static_cast<size_t>(index)]};
}

}  // namespace gapf::world
