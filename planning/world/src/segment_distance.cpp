#include "gapf/world/segment_distance.hpp"

#include "golden_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gapf::world {
namespace {

// The signed distances of surfaceDistance (common/obstacle.cpp), without the direction: the same
// formulas, so that the minimum found here is that of the function pathClearance always reported.
double sphereSigned(const Obstacle& o, const Vec3& p) { return (p - o.p_W).norm() - o.radius; }

double columnSigned(const Obstacle& o, const Vec3& p) {
  const double dx = p.x() - o.p_W.x(), dy = p.y() - o.p_W.y();
  const double u = std::sqrt(dx * dx + dy * dy) - o.radius;             // > 0: outside radially
  const double v = std::max(o.p_W.z() - p.z(), p.z() - (o.p_W.z() + o.height));  // > 0: outside vertically
  if (u <= 0.0 && v <= 0.0) return std::max(u, v);  // inside: minus the way out through the nearest face
  const double uu = std::max(u, 0.0), vv = std::max(v, 0.0);
  return std::sqrt(uu * uu + vv * vv);
}

double boxSigned(const Obstacle& o, const Vec3& p) {
  const Vec3 q = (p - o.p_W).cwiseAbs() - o.half_extents;
  if ((q.array() <= 0.0).all()) return q.maxCoeff();
  return q.cwiseMax(0.0).norm();
}

double signedDistance(const Obstacle& o, const Vec3& p) {
  switch (o.shape) {
    case Shape::Sphere: return sphereSigned(o, p);
    case Shape::Column: return columnSigned(o, p);
    case Shape::Box: return boxSigned(o, p);
  }
  return surfaceDistance(o, p).distance;
}

// Minimum of the convex f(t) = signed distance at a + t d over t in [lo, hi]. Golden-section
// search keeps a minimiser inside [lo, hi]; f is |d|-Lipschitz in t, so the best value seen is at
// most |d| (hi - lo) above the minimum: stop when that is below the tolerance.
// With a `decide` threshold it may stop early, once the answer to "minimum <= decide?" is
// known: at a value <= decide, or at a certified lower bound above it.
double goldenMin(const Obstacle& o, const Vec3& a, const Vec3& d, double lo, double hi,
                 double decide = std::numeric_limits<double>::quiet_NaN()) {
  auto f = [&](double t) { return signedDistance(o, a + t * d); };
  const double best = std::min(f(lo), f(hi));
  if (!(hi > lo) || best <= decide) return best;
  const detail::GoldenSearch r = detail::goldenSection(f, lo, hi, d.norm(), decide, kSegmentDistanceTolerance, 200);
  return r.decision >= 0 ? r.value : std::min(best, r.value);
}

double sphereSegment(const Obstacle& o, const Vec3& a, const Vec3& d) {
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((o.p_W - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return sphereSigned(o, a + t * d);
}

double columnSegment(const Obstacle& o, const Vec3& a, const Vec3& d, double decide) {
  const double z0 = o.p_W.z(), z1 = z0 + o.height;
  // [tlo, thi]: where the segment is within the column's height.
  double tlo = 0.0, thi = 1.0;
  bool in_height = true;
  if (std::abs(d.z()) < 1e-15) {
    in_height = a.z() >= z0 && a.z() <= z1;
  } else {
    double ta = (z0 - a.z()) / d.z(), tb = (z1 - a.z()) / d.z();
    if (ta > tb) std::swap(ta, tb);
    tlo = std::max(0.0, ta);
    thi = std::min(1.0, tb);
    in_height = tlo <= thi;
  }
  const double qx = a.x() - o.p_W.x(), qy = a.y() - o.p_W.y();
  const double A = d.x() * d.x() + d.y() * d.y();
  // The segment's closest approach to the axis within [lo, hi] (any t where the distance to the
  // axis is constant).
  auto closestToAxis = [&](double lo, double hi) {
    return A > 1e-24 ? std::clamp(-(qx * d.x() + qy * d.y()) / A, lo, hi) : lo;
  };
  if (in_height) {
    const double t = closestToAxis(tlo, thi);
    const double value = columnSigned(o, a + t * d);
    const double px = qx + t * d.x(), py = qy + t * d.y();
    if (px * px + py * py > o.radius * o.radius) {
      // Outside the side there: the distance is (distance to the axis) - r around t, which is
      // minimal at t unless t is an end of the height range inside the segment, where the
      // minimum may lie beyond, over the rim (distance to the axis still falling).
      const bool stuck_low = A > 1e-24 && t == tlo && tlo > 0.0 && A * tlo + (qx * d.x() + qy * d.y()) > 0.0;
      const bool stuck_high = A > 1e-24 && t == thi && thi < 1.0 && A * thi + (qx * d.x() + qy * d.y()) < 0.0;
      if (stuck_low) return std::min(value, goldenMin(o, a, d, 0.0, tlo, decide));
      if (stuck_high) return std::min(value, goldenMin(o, a, d, thi, 1.0, decide));
      return value;
    }
    return goldenMin(o, a, d, 0.0, 1.0, decide);  // enters (or touches) the column
  }
  if (std::abs(d.z()) < 1e-15) {
    // Level, above or below: the height offset is constant, the radial one smallest at the
    // closest approach to the axis.
    return columnSigned(o, a + closestToAxis(0.0, 1.0) * d);
  }
  return goldenMin(o, a, d, 0.0, 1.0, decide);  // over a cap and its rim
}

double boxSegment(const Obstacle& o, const Vec3& a, const Vec3& d, double decide) {
  // Outside, the squared distance is sum_i max(|x_i(t)| - h_i, 0)^2: on each piece between the
  // parameters where a coordinate crosses a face plane (at most six) a quadratic in t, minimal at
  // its vertex clamped to the piece.
  const Vec3 x0 = a - o.p_W;
  const Vec3& h = o.half_extents;
  double cuts[8];
  int n = 0;
  cuts[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) continue;
    for (double plane : {-h[i], h[i]}) {
      const double t = (plane - x0[i]) / d[i];
      if (t > 0.0 && t < 1.0) cuts[n++] = t;
    }
  }
  cuts[n++] = 1.0;
  for (int k = 2; k + 1 < n; ++k)  // insertion sort of the (at most six) inner cuts
    for (int j = k; j > 1 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  double best = std::min(boxSigned(o, a), boxSigned(o, a + d));
  for (int k = 0; k + 1 < n; ++k) {
    const double lo = cuts[k], hi = cuts[k + 1];
    if (!(hi > lo)) continue;
    const double tm = 0.5 * (lo + hi);
    double qa = 0.0, qb = 0.0;  // the piece's squared distance: qa t^2 + qb t + ...
    for (int i = 0; i < 3; ++i) {
      const double xm = x0[i] + tm * d[i];
      // g_i(t) = alpha + beta t on this piece (zero between the face planes)
      double alpha = 0.0, beta = 0.0;
      if (xm > h[i]) {
        alpha = x0[i] - h[i];
        beta = d[i];
      } else if (xm < -h[i]) {
        alpha = -h[i] - x0[i];
        beta = -d[i];
      }
      qa += beta * beta;
      qb += 2.0 * alpha * beta;
    }
    const double t = qa > 0.0 ? std::clamp(-qb / (2.0 * qa), lo, hi) : lo;
    best = std::min(best, boxSigned(o, a + t * d));
  }
  // Entering (or touching) the box: the signed distance inside is no quadratic; rounding can leave
  // a crossing point a hair outside, hence the tolerance.
  if (best <= kSegmentDistanceTolerance) return goldenMin(o, a, d, 0.0, 1.0, decide);
  return best;
}

}  // namespace

namespace {
double segmentDistance(const Obstacle& o, const Vec3& a_W, const Vec3& b_W, double decide) {
  const Vec3 d = b_W - a_W;
  switch (o.shape) {
    case Shape::Sphere: return sphereSegment(o, a_W, d);
    case Shape::Column: return columnSegment(o, a_W, d, decide);
    case Shape::Box: return boxSegment(o, a_W, d, decide);
  }
  return goldenMin(o, a_W, d, 0.0, 1.0, decide);
}
}  // namespace

double segmentSurfaceDistance(const Obstacle& o, const Vec3& a_W, const Vec3& b_W) {
  return segmentDistance(o, a_W, b_W, std::numeric_limits<double>::quiet_NaN());
}

bool segmentWithin(const Obstacle& o, const Vec3& a_W, const Vec3& b_W, double radius) {
  return segmentDistance(o, a_W, b_W, radius) <= radius;
}

}  // namespace gapf::world
