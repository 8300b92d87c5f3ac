// G-APF's per-step "furthest guide point within subgoal_spacing of X"
// skips whole guide segments by a distance bound (planning/src/subgoal_guide.hpp). It must give
// exactly the index of the scan over every point it replaces, on guides with long, short, zero-
// length and huge segments, for points on, near and far from the guide.
#include "../../planning/src/subgoal_guide.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gapf;
using namespace gapf::planning;

namespace {

// The scan the guide replaces (gapf_planner.cpp before the guide index).
int scanEveryPoint(const std::vector<Vec3>& guide, const Vec3& x, int from, double r2) {
  int progress = from;
  for (int j = from + 1; j < static_cast<int>(guide.size()); ++j)
    if ((guide[static_cast<size_t>(j)] - x).squaredNorm() <= r2) progress = j;
  return progress;
}

std::vector<Waypoint> polyline(std::mt19937_64& gen, double scale, int segments) {
  std::uniform_real_distribution<double> u(0.0, scale);
  std::vector<Waypoint> path{{Vec3(u(gen), u(gen), u(gen)), Stage::Start}};
  for (int i = 0; i < segments; ++i) {
    Vec3 next(u(gen), u(gen), u(gen));
    if (i % 5 == 3) next = path.back().p_W;                                          // zero length
    if (i % 7 == 2) next = path.back().p_W + Vec3(0.3, -0.2, 0.1) * (scale / 30.0);  // shorter than the spacing
    path.push_back({next, Stage::Irrt});
  }
  return path;
}

}  // namespace

TEST(SubgoalGuide, PointsAreTheGlobalPathResampledAtTheSpacing) {
  const std::vector<Waypoint> path{{Vec3(0, 0, 0), Stage::Start}, {Vec3(1.2, 0, 0), Stage::Irrt}, {Vec3(1.2, 0, 0), Stage::Irrt},
                                   {Vec3(1.2, 0.4, 0), Stage::Goal}};
  const detail::SubgoalGuide guide(path, 0.5);
  // 1.2 m in ceil(2.4) = 3 parts, the zero-length segment as one point, 0.4 m as one part.
  ASSERT_EQ(guide.points().size(), 6u);
  EXPECT_EQ(guide.last(), 5);
  EXPECT_EQ(guide.points()[0], Vec3(0, 0, 0));
  EXPECT_EQ(guide.points()[3], Vec3(1.2, 0, 0));
  EXPECT_EQ(guide.points()[4], Vec3(1.2, 0, 0));
  EXPECT_EQ(guide.points()[5], Vec3(1.2, 0.4, 0));
  for (size_t i = 1; i < guide.points().size(); ++i) EXPECT_LE((guide.points()[i] - guide.points()[i - 1]).norm(), 0.5 + 1e-12);
}

TEST(SubgoalGuide, FurthestWithinIsTheScanOfEveryPoint) {
  std::mt19937_64 gen(7);
  long queries = 0, hits = 0;
  for (const double scale : {30.0, 1e4, 1e9}) {
    for (int trial = 0; trial < 20; ++trial) {
      const double spacing = scale <= 30.0 ? 0.5 : scale / 50.0;
      const detail::SubgoalGuide guide(polyline(gen, scale, 2 + trial % 9), spacing);
      const auto& points = guide.points();
      std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
      std::normal_distribution<double> jitter(0.0, spacing);
      for (int q = 0; q < 300; ++q) {
        Vec3 x = points[pick(gen)];
        if (q % 3 == 1) x += Vec3(jitter(gen), jitter(gen), jitter(gen));
        if (q % 3 == 2) x += Vec3(jitter(gen), jitter(gen), jitter(gen)) * 10.0;
        // Points exactly at the radius, where rounding decides.
        if (q % 10 == 9) x = points[pick(gen)] + Vec3(spacing, 0, 0);
        const int from = std::uniform_int_distribution<int>(0, guide.last())(gen);
        const double r2 = spacing * spacing;
        const int expected = scanEveryPoint(points, x, from, r2);
        ASSERT_EQ(guide.furthestWithin(x, from, r2), expected) << "scale " << scale << " trial " << trial << " query " << q;
        ++queries;
        hits += expected != from;
      }
    }
  }
  // The queries must exercise both answers, not only "nothing within reach".
  EXPECT_GT(hits, queries / 4);
  EXPECT_LT(hits, queries);
}

TEST(SubgoalGuide, ANonFinitePointFindsNothing) {
  const detail::SubgoalGuide guide({{Vec3(0, 0, 0), Stage::Start}, {Vec3(5, 0, 0), Stage::Goal}}, 0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(guide.furthestWithin(Vec3(nan, 0, 0), 2, 0.25), 2);
  EXPECT_EQ(guide.furthestWithin(Vec3(std::numeric_limits<double>::infinity(), 0, 0), 0, 0.25), 0);
}
