#pragma once
// Nearest tree node for the RRT family (public so that tools/bench can measure it; not part of
// the planner contract, hence namespace detail), a k-d tree (nanoflann's dynamic index: a
// logarithmic set of static trees, O(log^2 n) amortised inserts, O(log^2 n) queries).
//
// It replaces a uniform hash grid whose cost grew with the distance from a query to the tree in
// cells (14 ms a query in a 1e6 m box, a hang at 1e12 m, int overflow at 1e308): a
// k-d tree's cost depends only on the number of nodes, whatever the bounds. Squared distances
// overflow to +inf beyond ~1e154 m; the planners keep their samples inside
// detail::samplingBounds() so that this never happens for tree nodes, and nearest() reports
// -1 (never an out-of-range index) if it ever did.
#include "gapf/common/frames.hpp"

// nanoflann 1.4.3 trips GCC 12's -Wmaybe-uninitialized on a member it fills before use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <nanoflann.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <limits>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace gapf::planning::detail {

// nanoflann's dataset adaptor over a vector of points (no precomputed bounding box).
struct PointCloud {
  std::vector<Vec3> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

class NearestIndex {
 public:
  NearestIndex() = default;

  // Points must be inserted with consecutive indices 0, 1, 2, ...
  void insert(int index, const Vec3& p) {
    if (index != static_cast<int>(cloud_.points.size())) throw std::logic_error("NearestIndex: indices must be consecutive");
    cloud_.points.push_back(p);
    const auto i = static_cast<std::uint32_t>(index);
    if (index_) {
      index_->addPoints(i, i);
    } else if (cloud_.points.size() > kScanBelow) {
      // nanoflann's constructor indexes every point already in the cloud.
      index_ = std::make_unique<Tree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
    }
  }

  std::size_t size() const { return cloud_.points.size(); }

  // Index of the nearest inserted point; -1 when empty (or when every distance overflows).
  int nearest(const Vec3& q) const {
    if (cloud_.points.empty()) return -1;
    if (!index_) {
      // A small tree: a linear scan, with nanoflann's squared L2 summed in the same order and its
      // strict comparison (the first of equals wins), so the answer is the k-d tree's.
      int best = -1;
      double best_d2 = std::numeric_limits<double>::max();
      for (std::size_t i = 0; i < cloud_.points.size(); ++i) {
        const double d2 = squaredDistance(cloud_.points[i], q);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = static_cast<int>(i);
        }
      }
      return best;
    }
    std::uint32_t idx = 0;
    double d2 = 0.0;
    nanoflann::KNNResultSet<double, std::uint32_t> result(1);
    result.init(&idx, &d2);
    index_->findNeighbors(result, q.data(), nanoflann::SearchParams());
    return result.size() == 1 ? static_cast<int>(idx) : -1;
  }

  // Indices of the inserted points within `radius` of q, ascending (deterministic order).
  void within(const Vec3& q, double radius, std::vector<int>& out) const {
    out.clear();
    if (cloud_.points.empty()) return;
    if (!index_) {
      const double r2 = radius * radius;
      for (std::size_t i = 0; i < cloud_.points.size(); ++i)
        if (squaredDistance(cloud_.points[i], q) < r2) out.push_back(static_cast<int>(i));  // nanoflann: strict
      return;
    }
    matches_.clear();
    nanoflann::RadiusResultSet<double, std::uint32_t> result(radius * radius, matches_);  // L2: squared
    index_->findNeighbors(result, q.data(), nanoflann::SearchParams());
    for (const auto& m : matches_) out.push_back(static_cast<int>(m.first));
    std::sort(out.begin(), out.end());
  }

 private:
  using Cloud = PointCloud;
  using Tree = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3,
                                                          std::uint32_t>;
  static constexpr std::size_t kLeafSize = 10;
  // Up to this many points a linear scan beats the k-d tree (paper-complex's connect trees hold
  // 15-35 nodes, and building the index per tree was a measurable part of G-APF's time there).
  static constexpr std::size_t kScanBelow = 64;

  static double squaredDistance(const Vec3& a, const Vec3& b) {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double diff = a[k] - b[k];
      d2 += diff * diff;
    }
    return d2;
  }

  Cloud cloud_;  // declared before index_: the index keeps a reference to it
  std::unique_ptr<Tree> index_;
  mutable std::vector<std::pair<std::uint32_t, double>> matches_;
};

// A k-d tree over a fixed point set (nanoflann's static index, one tree: cheaper queries than the
// dynamic index's set of trees), for searches over a finished roadmap.
class StaticNearestIndex {
 public:
  explicit StaticNearestIndex(std::vector<Vec3> points)
      : cloud_{std::move(points)}, index_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {
    index_.buildIndex();
  }

  // Up to k points nearest to q and closer than `radius`, nearest first (equal distances by
  // index), as (index, squared distance).
  void nearestK(const Vec3& q, std::size_t k, double radius, std::vector<std::pair<int, double>>& out) const {
    out.clear();
    if (cloud_.points.empty() || k == 0) return;
    idx_.resize(k);
    d2_.resize(k);
    nanoflann::KNNResultSet<double, std::uint32_t> result(k);
    result.init(idx_.data(), d2_.data());
    index_.findNeighbors(result, q.data(), nanoflann::SearchParams());
    const double r2 = radius * radius;
    for (std::size_t i = 0; i < result.size(); ++i)
      if (d2_[i] < r2) out.push_back({static_cast<int>(idx_[i]), d2_[i]});
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return a.second < b.second || (a.second == b.second && a.first < b.first);
    });
  }

 private:
  using Cloud = PointCloud;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::uint32_t>;
  static constexpr std::size_t kLeafSize = 10;
  Cloud cloud_;  // declared before index_: the index keeps a reference to it
  Tree index_;
  mutable std::vector<std::uint32_t> idx_;
  mutable std::vector<double> d2_;
};

}  // namespace gapf::planning::detail
