// Lifting on synthetic geometry: known objects seen through a known camera (gapf::cameraPose),
// boxes from projecting their surfaces; the lifted obstacle must come back where it was.
#include "gapf/mapping/lifting.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

using namespace gapf;
using namespace gapf::mapping;
using gapf::mapping::test::boxOf;

namespace {

CameraIntrinsics camera() { return CameraIntrinsics::fromHorizontalFov(1280, 720, 80.0); }

struct Case {
  const char* name;
  gapf::Obstacle truth;
  Transform T_W_C;
};

void expectLifted(const Case& c, const LiftConfig& cfg, double pos_tol, double height_tol_rel,
                  double radius_tol_rel = 0.1) {
  SCOPED_TRACE(c.name);
  const CameraIntrinsics k = camera();
  auto box = boxOf(c.truth, k, c.T_W_C);
  ASSERT_TRUE(box.has_value());
  ASSERT_TRUE(test::insideImage(*box, k)) << box->x1 << " " << box->y1 << " " << box->x2 << " " << box->y2;
  const Lifter lifter(k, cfg);
  const LiftResult r = lifter.lift(*box, c.T_W_C, 7);
  ASSERT_TRUE(r.observation.has_value()) << r.rejected;
  const LiftedObservation& o = *r.observation;
  EXPECT_EQ(o.frame_index, 7);
  EXPECT_EQ(o.cls, c.truth.cls);
  EXPECT_LT((o.foot_W - test::footOf(c.truth)).norm(), pos_tol)
      << "foot " << o.foot_W.transpose() << " truth " << test::footOf(c.truth).transpose();
  EXPECT_TRUE(o.height_measured);
  EXPECT_NEAR(o.height, test::topOf(c.truth), height_tol_rel * test::topOf(c.truth));
  const gapf::Obstacle lifted = o.toObstacle("x");
  EXPECT_EQ(lifted.shape, c.truth.shape);
  const double true_r = c.truth.shape == gapf::Shape::Box ? c.truth.half_extents.x() : c.truth.radius;
  EXPECT_NEAR(o.radius, true_r, radius_tol_rel * true_r + 0.03);
}

std::vector<Case> obliqueCases() {
  return {
      {"pole ahead, oblique", test::column(ObstacleClass::Pole, Vec3(3, 45, 0), 0.4, 12), cameraPose(Vec3(0, 0, 25), 0, -30, 0)},
      {"thick pole to the side, heading 60", test::column(ObstacleClass::Pole, Vec3(30, 12, 0), 0.6, 9), cameraPose(Vec3(0, 0, 20), 60, -25, 0)},
      {"tree with trunk", test::tree(Vec3(-8, 35, 7), 2.0), cameraPose(Vec3(0, 0, 30), 350, -35, 0)},
      {"building, heading 200", test::building(Vec3(-10, -40, 6), Vec3(3, 3, 6)), cameraPose(Vec3(0, 0, 35), 200, -40, 0)},
      {"pole, rolled camera", test::column(ObstacleClass::Pole, Vec3(-5, 40, 0), 0.3, 14), cameraPose(Vec3(2, 1, 30), 5, -35, 4)},
      {"steep view, pitch -70", test::column(ObstacleClass::Pole, Vec3(4, 12, 0), 0.4, 10), cameraPose(Vec3(0, 0, 40), 0, -70, 0)},
  };
}

}  // namespace

LiftConfig sphereCrowns() {
  LiftConfig cfg;
  cfg.tree_canopy_aspect = 1.0;  // the test trees are spheres
  return cfg;
}

TEST(Lifting, ObliqueViewsRecoverPositionAndHeightWithinCentimetres) {
  for (const Case& c : obliqueCases()) expectLifted(c, sphereCrowns(), 0.05, 0.02);
}

TEST(Lifting, SpheroidCrownsWithTheDefaultAspect) {
  // A crown 3 m wide and 2.25 m tall (aspect 0.75, the default) on a trunk, 2.75 m clear under
  // the crown. Seen obliquely the trunk's foot is in view and fixes everything. Seen steeply the
  // crown hides it: then the clear-height prior decides the scale, exact when it is right...
  const CameraIntrinsics k = camera();
  const Vec3 centre(6, 30, 5.0);
  LiftConfig cfg;
  cfg.tree_clear_height_m = 2.75;
  for (double pitch : {-35.0, -70.0}) {
    SCOPED_TRACE(pitch);
    const Transform T = cameraPose(Vec3(0, pitch < -50 ? 20 : 0, 30), 0, pitch, 0);
    auto box = test::boxOfPoints(test::spheroidTree(centre, 3.0, 2.25), ObstacleClass::Tree, 0.9, k, T);
    ASSERT_TRUE(box && test::insideImage(*box, k));
    const auto r = Lifter(k, cfg).lift(*box, T);
    ASSERT_TRUE(r.observation) << r.rejected;
    EXPECT_LT((r.observation->foot_W - Vec3(6, 30, 0)).norm(), 0.05);
    EXPECT_NEAR(r.observation->radius, 3.0, 0.05);
    EXPECT_NEAR(r.observation->height, 7.25, 0.1);
    const auto o = r.observation->toObstacle();
    EXPECT_NEAR((o.p_W - centre).norm(), 0.0, 0.1);  // the planning sphere sits on the crown's centre
  }
  // ...and off by a few per cent of the range when it is not (default 2 m instead of 2.75 m).
  const Transform T = cameraPose(Vec3(0, 20, 30), 0, -70, 0);
  auto box = test::boxOfPoints(test::spheroidTree(centre, 3.0, 2.25), ObstacleClass::Tree, 0.9, k, T);
  const auto r = Lifter(k).lift(*box, T);
  ASSERT_TRUE(r.observation);
  const double err = (r.observation->foot_W - Vec3(6, 30, 0)).norm();
  EXPECT_GT(err, 0.05);
  EXPECT_LT(err, 0.5);
}

TEST(Lifting, SignPlatesOnPostsFacingAnyWay) {
  // The foot is the post's, wherever the plate faces; the top is the plate's top.
  const CameraIntrinsics k = camera();
  const Transform T = cameraPose(Vec3(0, 0, 25), 10, -50, 0);
  for (double facing : {10.0, 190.0, 60.0, 120.0}) {
    SCOPED_TRACE(facing);
    auto box = test::boxOfPoints(test::signPoints(Vec3(4, 22, 0), 3.8, 1.4, 1.0, facing), ObstacleClass::Sign, 0.9, k, T);
    ASSERT_TRUE(box && test::insideImage(*box, k));
    const auto r = Lifter(k).lift(*box, T);
    ASSERT_TRUE(r.observation) << r.rejected;
    EXPECT_LT((r.observation->foot_W - Vec3(4, 22, 0)).norm(), 0.25);
    // Face-on plates give the top exactly; turned plates reach further back, so their far top
    // corner reads a little high (never low: the estimate errs on the safe side).
    const bool face_on = std::abs(std::remainder(facing - 10.0, 180.0)) < 1.0;
    EXPECT_GT(r.observation->height, 3.8 - 0.15);
    EXPECT_LT(r.observation->height, 3.8 + (face_on ? 0.15 : 0.7));
  }
}

TEST(Lifting, BoxesCutByTheBorder) {
  const CameraIntrinsics k = camera();
  const Transform T = cameraPose(Vec3(0, 0, 25), 0, -30, 0);
  const auto truth = test::column(ObstacleClass::Pole, Vec3(3, 45, 0), 0.4, 12);
  auto box = boxOf(truth, k, T);
  ASSERT_TRUE(box);
  // Top cut: the pole reaches at least to the border (a one-sided residual); flagged truncated.
  Detection2D top_cut = *box;
  top_cut.y1 = 0.0;
  const auto r = Lifter(k).lift(top_cut, T);
  ASSERT_TRUE(r.observation) << r.rejected;
  EXPECT_TRUE(r.observation->truncated);
  // Without its top the lean of the pole is unknown, which blurs its lateral position a little.
  EXPECT_LT((r.observation->foot_W - Vec3(3, 45, 0)).norm(), 0.3);
  EXPECT_FALSE(Lifter(k).lift(*box, T).observation->truncated);
  // Two edges cut: too little left to place a pole; a building (mapped as the part in view)
  // needs two uncut edges, so three cut edges reject it too.
  Detection2D corner{0.0, 0.0, 40.0, 150.0, ObstacleClass::Pole, 0.9};
  const auto c = Lifter(k).lift(corner, T);
  EXPECT_FALSE(c.observation);
  EXPECT_NE(c.rejected.find("outside the image"), std::string::npos) << c.rejected;
  Detection2D three{0.0, 0.0, double(k.width), 150.0, ObstacleClass::Building, 0.9};
  const auto t = Lifter(k).lift(three, T);
  EXPECT_FALSE(t.observation);
  EXPECT_NE(t.rejected.find("outside the image"), std::string::npos) << t.rejected;
}

TEST(Lifting, DirectEstimateWithoutRefinementIsCloseButCoarser) {
  LiftConfig cfg;
  cfg.refine = false;
  // The geometric construction alone (no fit): within half a metre, 20 % of the height and 50 % of
  // the radius.
  cfg.tree_canopy_aspect = 1.0;
  for (const Case& c : obliqueCases()) expectLifted(c, cfg, 0.5, 0.2, 0.5);
}

TEST(Lifting, DistortedCameraIsUndistortedBeforeLifting) {
  CameraIntrinsics k = camera();
  k.distortion = {-0.12, 0.03, 0.001, -0.0005, 0.0};
  const Case c{"distorted pole", test::column(ObstacleClass::Pole, Vec3(-12, 40, 0), 0.4, 12), cameraPose(Vec3(0, 0, 25), 0, -30, 0)};
  auto box = boxOf(c.truth, k, c.T_W_C);
  ASSERT_TRUE(box);
  const auto with = Lifter(k).lift(*box, c.T_W_C);
  ASSERT_TRUE(with.observation) << with.rejected;
  EXPECT_LT((with.observation->foot_W - test::footOf(c.truth)).norm(), 0.15);
  EXPECT_NEAR(with.observation->height, 12.0, 0.3);
  // Ignoring the distortion puts it measurably elsewhere: the undistortion matters.
  CameraIntrinsics plain = k;
  plain.distortion = {0, 0, 0, 0, 0};
  const auto without = Lifter(plain).lift(*box, c.T_W_C);
  ASSERT_TRUE(without.observation);
  const double err_with = (with.observation->foot_W - test::footOf(c.truth)).norm();
  const double err_without = (without.observation->foot_W - test::footOf(c.truth)).norm();
  EXPECT_GT(err_without, 0.1);
  EXPECT_GT(err_without, 2.0 * err_with);
}

TEST(Lifting, NadirViewOverTheObjectUsesTheClassDefaultHeight) {
  // Looking straight down at a pole right below: its top edge says nothing about its height.
  LiftConfig cfg;
  cfg.default_height_m[static_cast<std::size_t>(ObstacleClass::Pole)] = 9.0;
  const auto truth = test::column(ObstacleClass::Pole, Vec3(0.4, 0.3, 0), 1.0, 12);
  const Transform T = cameraPose(Vec3(0, 0, 40), 0, -90, 0);
  auto box = boxOf(truth, camera(), T);
  ASSERT_TRUE(box);
  const auto r = Lifter(camera(), cfg).lift(*box, T);
  ASSERT_TRUE(r.observation) << r.rejected;
  EXPECT_FALSE(r.observation->height_measured);
  EXPECT_NEAR(r.observation->height, 9.0, 1.0);
  EXPECT_LT((r.observation->foot_W - test::footOf(truth)).norm(), 0.2);
}

TEST(Lifting, NadirViewOffCentreStillMeasuresHeight) {
  // Off the nadir point the far edge is an oblique ray again (the column leans outwards).
  const auto truth = test::column(ObstacleClass::Pole, Vec3(5, 10, 0), 0.5, 12);  // off the diagonal: no mirror ambiguity
  const Transform T = cameraPose(Vec3(0, 0, 40), 0, -90, 0);
  expectLifted({"nadir, off centre", truth, T}, sphereCrowns(), 0.05, 0.03);
}

TEST(Lifting, RejectsBoxesThatCannotBeOnTheGround) {
  const CameraIntrinsics k = camera();
  const Transform level = cameraPose(Vec3(0, 0, 20), 0, 0, 0);
  Detection2D sky{600, 100, 680, 200, ObstacleClass::Tree, 0.8};  // above the horizon
  auto r = Lifter(k).lift(sky, level);
  EXPECT_FALSE(r.observation);
  EXPECT_NE(r.rejected.find("does not hit the ground"), std::string::npos) << r.rejected;

  // A box whose foot is just below the horizon lies kilometres away.
  Detection2D far{600, 330, 680, 380, ObstacleClass::Pole, 0.8};
  r = Lifter(k).lift(far, cameraPose(Vec3(0, 0, 20), 0, -5, 0));
  EXPECT_FALSE(r.observation);
  EXPECT_NE(r.rejected.find("maximum range"), std::string::npos) << r.rejected;

  // The foot cut by the bottom border: the base is not in view.
  Detection2D cut{600, 500, 680, 720, ObstacleClass::Pole, 0.8};
  r = Lifter(k).lift(cut, cameraPose(Vec3(0, 0, 20), 0, -30, 0));
  EXPECT_FALSE(r.observation);
  EXPECT_NE(r.rejected.find("outside the image"), std::string::npos) << r.rejected;

  Detection2D tiny{600, 500, 601, 501, ObstacleClass::Pole, 0.8};
  EXPECT_FALSE(Lifter(k).lift(tiny, cameraPose(Vec3(0, 0, 20), 0, -30, 0)).observation);
}

TEST(Lifting, ProjectedBoxMatchesDenseSampling) {
  const CameraIntrinsics k = camera();
  const Transform T = cameraPose(Vec3(0, 0, 30), 15, -35, 2);
  for (const auto& o : {test::tree(Vec3(2, 30, 6), 2.5), test::column(ObstacleClass::Sign, Vec3(-4, 28, 0), 0.6, 7),
                        test::building(Vec3(6, 40, 5), Vec3(4, 3, 5))}) {
    auto dense = boxOf(o, k, T, /*with_trunk=*/true);
    auto mine = projectedBox(o, k, T, o.shape == gapf::Shape::Sphere ? std::optional<double>(0.0) : std::nullopt);
    ASSERT_TRUE(dense && mine);
    EXPECT_NEAR(mine->x1, dense->x1, 0.5);
    EXPECT_NEAR(mine->x2, dense->x2, 0.5);
    EXPECT_NEAR(mine->y1, dense->y1, 0.5);
    EXPECT_NEAR(mine->y2, dense->y2, 0.5);
  }
  // Spheroids through the dual quadric, against dense sampling (no trunk: drop its point).
  for (double b : {1.0, 2.0, 3.5}) {
    auto pts = test::spheroidTree(Vec3(-3, 35, 8), 2.5, b);
    pts.erase(pts.begin());
    auto dense = test::boxOfPoints(pts, ObstacleClass::Tree, 1.0, k, T);
    auto mine = projectedSpheroidBox(Vec3(-3, 35, 8), 2.5, b, k, T);
    ASSERT_TRUE(dense && mine);
    EXPECT_NEAR(mine->x1, dense->x1, 0.5);
    EXPECT_NEAR(mine->x2, dense->x2, 0.5);
    EXPECT_NEAR(mine->y1, dense->y1, 0.5);
    EXPECT_NEAR(mine->y2, dense->y2, 0.5);
  }
}

TEST(Lifting, ShapesFollowTheClass) {
  LiftedObservation o;
  o.foot_W = Vec3(1, 2, 0);
  o.radius = 1.5;
  o.height = 9;
  o.cls = ObstacleClass::Tree;
  auto t = o.toObstacle("a");
  EXPECT_EQ(t.shape, gapf::Shape::Sphere);
  EXPECT_NEAR(t.p_W.z() + t.radius, 9.0, 1e-12);  // canopy top at the measured height
  o.cls = ObstacleClass::Pole;
  auto p = o.toObstacle("b");
  EXPECT_EQ(p.shape, gapf::Shape::Column);
  EXPECT_EQ(p.p_W, Vec3(1, 2, 0));
  EXPECT_EQ(p.height, 9.0);
  o.cls = ObstacleClass::Building;
  auto b = o.toObstacle("c");
  EXPECT_EQ(b.shape, gapf::Shape::Box);
  EXPECT_NEAR(b.bounds().min.z(), 0.0, 1e-12);
  EXPECT_NEAR(b.bounds().max.z(), 9.0, 1e-12);
  for (const auto& ob : {t, p, b}) EXPECT_NO_THROW(gapf::validate(ob));
}

TEST(Lifting, NearNadirCrownIsNotMistakenForATallLeaningTree) {
  // Near nadir, a short crown hiding its trunk and a tall thin tree whose trunk leans out of the
  // crown can give the same box; the implausible clear height of the second loses.
  const CameraIntrinsics k = camera();
  const Transform T = cameraPose(Vec3(0, 0, 35), 0, -85, 0);
  const Vec3 c2(3, 6, 2.0 + 0.75 * 1.8);  // crown 3.6 m wide, 2.7 m tall, 2 m clear under it
  auto box = test::boxOfPoints(test::spheroidTree(c2, 1.8, 0.75 * 1.8), ObstacleClass::Tree, 0.9, k, T);
  ASSERT_TRUE(box && test::insideImage(*box, k));
  const auto r = Lifter(k).lift(*box, T);
  ASSERT_TRUE(r.observation) << r.rejected;
  EXPECT_LT((r.observation->foot_W - Vec3(3, 6, 0)).norm(), 0.15);
  EXPECT_NEAR(r.observation->height, 2.0 + 2 * 0.75 * 1.8, 0.3);
}

TEST(Lifting, BuildingsCutAtTheSideAreMappedAsThePartInView) {
  const CameraIntrinsics k = camera();
  const Transform T = cameraPose(Vec3(0, 0, 35), 0, -45, 0);
  const auto b = test::building(Vec3(-10, 40, 6), Vec3(5, 5, 6));
  auto box = boxOf(b, k, T);
  ASSERT_TRUE(box && test::insideImage(*box, k));
  EXPECT_TRUE(Lifter(k).lift(*box, T).observation);
  // Its top cut in an oblique view: the footprint is in view, but the unknown height leaves the
  // lean of the side walls open, which blurs the position by about a metre here.
  Detection2D top = *box;
  top.y1 = 0.0;
  const auto t = Lifter(k).lift(top, T);
  ASSERT_TRUE(t.observation) << t.rejected;
  EXPECT_TRUE(t.observation->truncated);
  EXPECT_LT((t.observation->foot_W - Vec3(-10, 40, 0)).norm(), 1.5);
  EXPECT_GE(t.observation->height, 10.0);  // at least the class default when the top is not seen

  // A wide building straddling the left border (and, seen this close, the top): only its
  // right part is in view.
  const auto wide = test::building(Vec3(-36, 32, 5), Vec3(9, 7, 5));
  auto full = boxOf(wide, k, T);
  ASSERT_TRUE(full);
  ASSERT_LT(full->x1, 0.0);
  ASSERT_GT(full->x2, 100.0);
  Detection2D cut = *full;
  cut.x1 = std::max(0.0, cut.x1);
  cut.y1 = std::max(0.0, cut.y1);
  const auto p = Lifter(k).lift(cut, T);
  ASSERT_TRUE(p.observation) << p.rejected;
  EXPECT_TRUE(p.observation->truncated);
  // The part in view lies inside the true footprint, no larger than it: nothing is invented.
  const Vec3 f = p.observation->foot_W;
  EXPECT_LE(std::abs(f.x() - wide.p_W.x()), wide.half_extents.x()) << f.transpose();
  EXPECT_LE(std::abs(f.y() - wide.p_W.y()), wide.half_extents.y()) << f.transpose();
  EXPECT_LE(p.observation->radius, wide.half_extents.x());
  // Rejected on request.
  LiftConfig strict;
  strict.reject_building_side_cut = true;
  const auto r = Lifter(k, strict).lift(cut, T);
  EXPECT_FALSE(r.observation);
  EXPECT_NE(r.rejected.find("building cut at the side"), std::string::npos) << r.rejected;
}
