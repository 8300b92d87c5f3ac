// Fusion across frames: noisy repeated views of known objects (seeded) must give one obstacle per
// object, with the right observation counts and a position error that shrinks with more views.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/lifting.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gapf;
using namespace gapf::mapping;

namespace {

LiftedObservation obsAt(ObstacleClass cls, double x, double y, double conf, int frame, double r = 0.5, double h = 10) {
  LiftedObservation o;
  o.cls = cls;
  o.confidence = conf;
  o.foot_W = Vec3(x, y, 0);
  o.radius = r;
  o.height = h;
  o.height_measured = true;
  o.range_m = 30;
  o.frame_index = frame;
  return o;
}

struct World {
  std::vector<gapf::Obstacle> truth;
};

World scene() {
  World w;
  w.truth.push_back(test::column(ObstacleClass::Pole, Vec3(-6, 40, 0), 0.3, 12, 0.8));
  w.truth.push_back(test::column(ObstacleClass::Pole, Vec3(-2, 41, 0), 0.3, 10, 0.7));  // 4 m from the first
  w.truth.push_back(test::column(ObstacleClass::Sign, Vec3(8, 55, 0), 0.6, 6, 0.9));
  w.truth.push_back(test::tree(Vec3(12, 35, 6), 2.0, 0.85));
  w.truth.push_back(test::building(Vec3(-15, 70, 8), Vec3(4, 4, 8), 0.95));
  return w;
}

// Flies north along x = 0 at 30 m, camera pitched -35; each visible object's box gets Gaussian
// noise on its edges. Returns the fuser after `frames` frames and how often each object was seen.
struct Flight {
  std::vector<FusedObstacle> fused;
  std::vector<int> seen;
  std::vector<double> single_frame_error;  // mean per-frame foot error per object
};

Flight fly(const World& w, int frames, double noise_px, std::uint64_t seed) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 80);
  LiftConfig cfg;
  cfg.tree_canopy_aspect = 1.0;  // the scene's trees are spheres
  const Lifter lifter(k, cfg);
  ObstacleFuser fuser;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  Flight f;
  f.seen.assign(w.truth.size(), 0);
  f.single_frame_error.assign(w.truth.size(), 0.0);
  for (int i = 0; i < frames; ++i) {
    const Transform T = cameraPose(Vec3(0, -20 + 1.0 * i, 30), 0, -35, 0);
    std::vector<LiftedObservation> frame;
    for (std::size_t j = 0; j < w.truth.size(); ++j) {
      // Signs are plates on posts (the lifting model); the rest are their planning shapes.
      const auto& t = w.truth[j];
      auto box = t.cls == ObstacleClass::Sign
                     ? test::boxOfPoints(test::signPoints(t.p_W, t.height, 2 * t.radius, 1.5 * t.radius, 180.0),
                                         t.cls, t.confidence, k, T)
                     : test::boxOf(t, k, T);
      if (!box || !test::insideImage(*box, k)) continue;
      box->x1 += noise(rng);
      box->x2 += noise(rng);
      box->y1 += noise(rng);
      box->y2 += noise(rng);
      const auto r = lifter.lift(*box, T, i);
      if (!r.observation) continue;
      ++f.seen[j];
      f.single_frame_error[j] += (r.observation->foot_W - test::footOf(w.truth[j])).norm();
      frame.push_back(*r.observation);
    }
    fuser.addFrame(frame);
  }
  for (std::size_t j = 0; j < w.truth.size(); ++j)
    if (f.seen[j] > 0) f.single_frame_error[j] /= f.seen[j];
  f.fused = fuser.obstacles();
  return f;
}

// The fused obstacle nearest to the truth's foot, with its distance.
std::pair<const FusedObstacle*, double> nearest(const std::vector<FusedObstacle>& fused, const gapf::Obstacle& t) {
  const FusedObstacle* best = nullptr;
  double d = 1e300;
  for (const auto& f : fused) {
    const double e = (f.obstacle.p_W.head<2>() - t.p_W.head<2>()).norm();
    if (f.obstacle.cls == t.cls && e < d) {
      d = e;
      best = &f;
    }
  }
  return {best, d};
}

}  // namespace

TEST(Fusion, NoisyRepeatedViewsGiveOneObstaclePerObject) {
  const World w = scene();
  const Flight f = fly(w, 30, 1.5, 42);
  ASSERT_EQ(f.fused.size(), w.truth.size());
  for (std::size_t j = 0; j < w.truth.size(); ++j) {
    SCOPED_TRACE(j);
    ASSERT_GT(f.seen[j], 5);
    auto [ob, err] = nearest(f.fused, w.truth[j]);
    ASSERT_TRUE(ob);
    EXPECT_EQ(ob->observations, f.seen[j]);
    EXPECT_EQ(ob->obstacle.shape, w.truth[j].shape);
    EXPECT_LT(err, 0.5);
    EXPECT_LT(err, f.single_frame_error[j]);  // fusing beats a typical single view
    EXPECT_NEAR(ob->obstacle.bounds().max.z(), test::topOf(w.truth[j]), 0.1 * test::topOf(w.truth[j]));
    // Eq. 7 from the fused confidence (all views carry the truth's confidence here).
    EXPECT_NEAR(ob->obstacle.confidence, w.truth[j].confidence, 1e-12);
    EXPECT_NEAR(ob->threat_distance, threatDistance(w.truth[j].cls, w.truth[j].confidence), 1e-12);
    EXPECT_NO_THROW(gapf::validate(ob->obstacle));
  }
  for (std::size_t i = 0; i < f.fused.size(); ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "m%04d", static_cast<int>(i + 1));
    EXPECT_EQ(f.fused[i].obstacle.id, id);
  }
}

TEST(Fusion, PositionErrorShrinksWithMoreObservations) {
  // Averaged over seeds and objects: more frames, smaller fused error.
  const World w = scene();
  auto meanError = [&](int frames) {
    double sum = 0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Flight f = fly(w, frames, 4.0, seed);
      for (const auto& t : w.truth) {
        auto [ob, err] = nearest(f.fused, t);
        if (!ob) continue;
        sum += err;
        ++n;
      }
    }
    return sum / n;
  };
  const double e3 = meanError(3), e10 = meanError(10), e40 = meanError(40);
  EXPECT_LT(e10, e3);
  EXPECT_LT(e40, e10);
}

TEST(Fusion, SameSeedSameResult) {
  const World w = scene();
  const Flight a = fly(w, 20, 2.0, 7), b = fly(w, 20, 2.0, 7);
  ASSERT_EQ(a.fused.size(), b.fused.size());
  for (std::size_t i = 0; i < a.fused.size(); ++i) {
    EXPECT_EQ(a.fused[i].obstacle.p_W, b.fused[i].obstacle.p_W);
    EXPECT_EQ(a.fused[i].obstacle.radius, b.fused[i].obstacle.radius);
    EXPECT_EQ(a.fused[i].observations, b.fused[i].observations);
  }
}

TEST(Fusion, GatingSeparatesClassesAndNeighbours) {
  ObstacleFuser fuser;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.3);
  for (int i = 0; i < 20; ++i) {
    fuser.addFrame({obsAt(ObstacleClass::Pole, 0 + n(rng), 0 + n(rng), 0.8, i),
                    obsAt(ObstacleClass::Pole, 6 + n(rng), 0 + n(rng), 0.8, i),
                    obsAt(ObstacleClass::Sign, 0 + n(rng), 0 + n(rng), 0.6, i)});  // same place, other class
  }
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 3u);
  for (const auto& o : out) EXPECT_EQ(o.observations, 20);
  EXPECT_EQ(out[0].obstacle.cls, ObstacleClass::Pole);
  EXPECT_EQ(out[2].obstacle.cls, ObstacleClass::Sign);
  EXPECT_NEAR(out[0].obstacle.p_W.x(), 0.0, 0.25);
  EXPECT_NEAR(out[1].obstacle.p_W.x(), 6.0, 0.25);
  EXPECT_GT(out[0].position_spread_m, 0.2);
  EXPECT_LT(out[0].position_spread_m, 0.7);
  EXPECT_EQ(out[0].first_frame, 0);
  EXPECT_EQ(out[0].last_frame, 19);
}

TEST(Fusion, TwoDetectionsInOneFrameAreTwoObjects) {
  // Closer than the gate, but seen side by side in the same frame: never merged.
  ObstacleFuser fuser;
  fuser.addFrame({obsAt(ObstacleClass::Pole, 0, 0, 0.9, 0), obsAt(ObstacleClass::Pole, 1.0, 0, 0.9, 0)});
  fuser.addFrame({obsAt(ObstacleClass::Pole, 0.05, 0, 0.9, 1), obsAt(ObstacleClass::Pole, 1.05, 0, 0.9, 1)});
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].observations, 2);
  EXPECT_EQ(out[1].observations, 2);
  EXPECT_NEAR(out[1].obstacle.p_W.x(), 1.025, 1e-9);
}

// The detector boxes a building and, besides, its facade (a box inside the building's), seen
// straight down: the facade's foot lies metres off, so it makes a track of its own, which is left
// out of the map when every one of its boxes lay inside a larger building box of its frame. A
// building seen apart in some frame stays; oblique views (a building in front of a taller one)
// keep both.
TEST(Fusion, ABuildingBoxInsideALargerOneOfEveryFrameIsPartOfIt) {
  double pitch = -90.0;
  // Ground boxes: the building's 16 m across, its facade's a 4 m strip along its west side.
  auto building = [&](double x, int frame, std::array<double, 4> box) {
    LiftedObservation o = obsAt(ObstacleClass::Building, x, 0, 0.9, frame, 8, 20);
    o.box_px = box;
    const bool facade = box[2] - box[0] < 100;
    o.ground_box = facade ? Eigen::AlignedBox2d(Eigen::Vector2d(-2, -8), Eigen::Vector2d(2, 8))
                          : Eigen::AlignedBox2d(Eigen::Vector2d(-2, -8), Eigen::Vector2d(14, 8));
    o.camera = CameraIntrinsics::fromHorizontalFov(800, 600, 66);
    o.T_W_C = cameraPose(Vec3(5, -10 + 5.0 * frame, 100), 0, pitch, 0);
    return o;
  };
  auto fuse = [&](const FusionConfig& cfg, bool facade_alone_once) {
    ObstacleFuser fuser(cfg);
    for (int k = 0; k < 4; ++k)
      fuser.addFrame({building(10.0 + 0.1 * k, k, {300, 100 + 10.0 * k, 500, 300 + 10.0 * k}),
                      building(0.0, k, {295, 100 + 10.0 * k, 350, 300 + 10.0 * k})});
    if (facade_alone_once) fuser.addFrame({building(0.2, 4, {295, 100, 350, 300})});
    return fuser.obstacles();
  };
  const auto out = fuse({}, false);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].obstacle.p_W.x(), 10.15, 1e-9);
  EXPECT_EQ(out[0].observations, 4);
  EXPECT_EQ(fuse({}, true).size(), 2u);
  FusionConfig off;
  off.part_box_share = 0.0;
  EXPECT_EQ(fuse(off, false).size(), 2u);
  // Seen first with its facade, then alone with feet nearer the facade's (a nadir view's foot is
  // poor): the whole boxes join the building's track, not the facade's.
  pitch = -90.0;
  {
    ObstacleFuser fuser;
    fuser.addFrame({building(10.0, 0, {300, 100, 500, 300}), building(0.0, 0, {295, 100, 350, 300})});
    for (int k = 1; k < 4; ++k) fuser.addFrame({building(2.0, k, {300, 100 + 10.0 * k, 500, 300 + 10.0 * k})});
    const auto one = fuser.obstacles();
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].observations, 4);
  }
  pitch = -60.0;
  EXPECT_EQ(fuse({}, false).size(), 2u);
}

TEST(Fusion, ConfidenceWeightedMeanTopKConfidenceAndMinObservations) {
  FusionConfig cfg;
  cfg.min_observations = 2;
  cfg.confidence_top_k = 2;
  ObstacleFuser fuser(cfg);
  fuser.addFrame({obsAt(ObstacleClass::Tree, 0, 0, 0.9, 0, 2.0, 8), obsAt(ObstacleClass::Building, 50, 50, 0.9, 0, 5, 10)});
  fuser.addFrame({obsAt(ObstacleClass::Tree, 1, 0, 0.3, 1, 2.0, 8)});
  fuser.addFrame({obsAt(ObstacleClass::Tree, 0, 1, 0.6, 2, 2.0, 8)});
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 1u);  // the building was seen once
  EXPECT_EQ(fuser.trackCount(), 2u);
  const auto& t = out[0];
  EXPECT_EQ(t.obstacle.id, "m0001");
  EXPECT_EQ(t.observations, 3);
  // Position: sum(conf * x) / sum(conf).
  EXPECT_NEAR(t.obstacle.p_W.x(), 0.3 / 1.8, 1e-12);
  EXPECT_NEAR(t.obstacle.p_W.y(), 0.6 / 1.8, 1e-12);
  // Confidence: mean of the two highest (0.9, 0.6).
  EXPECT_NEAR(t.obstacle.confidence, 0.75, 1e-12);
  EXPECT_NEAR(t.threat_distance, 1.0 * 1.5 / 0.75, 1e-12);  // Eq. 7, tree eta = 1.5
  EXPECT_EQ(t.obstacle.shape, gapf::Shape::Sphere);
  EXPECT_NEAR(t.obstacle.p_W.z() + t.obstacle.radius, 8.0, 1e-12);
}

TEST(Fusion, TruncatedViewsCountLittle) {
  ObstacleFuser fuser;  // truncated_weight 0.1
  auto cut = obsAt(ObstacleClass::Building, 10, 0, 0.9, 0, 4, 10);
  cut.truncated = true;
  fuser.addFrame({cut});
  fuser.addFrame({obsAt(ObstacleClass::Building, 8, 0, 0.9, 1, 4, 10)});
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].obstacle.p_W.x(), (0.09 * 10 + 0.9 * 8) / 0.99, 1e-12);
  EXPECT_EQ(out[0].observations, 2);
}

TEST(Fusion, AnOccasionalBadLiftDoesNotDragTheEstimate) {
  ObstacleFuser fuser;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 0.1);
  for (int i = 0; i < 10; ++i) fuser.addFrame({obsAt(ObstacleClass::Pole, n(rng), n(rng), 0.8, i)});
  fuser.addFrame({obsAt(ObstacleClass::Pole, 3.0, 0.0, 0.8, 10)});  // inside the gate, 3 m off
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].observations, 11);
  EXPECT_LT(out[0].obstacle.p_W.head<2>().norm(), 0.1);  // a plain mean would be ~0.27 m off
}

TEST(Fusion, MeasuredHeightsWinOverDefaults) {
  ObstacleFuser fuser;
  auto a = obsAt(ObstacleClass::Pole, 0, 0, 0.9, 0, 0.4, 8.0);
  a.height_measured = false;  // nadir view: class default
  auto b = obsAt(ObstacleClass::Pole, 0, 0, 0.5, 1, 0.4, 13.0);
  auto c = obsAt(ObstacleClass::Pole, 0, 0, 0.5, 2, 0.4, 15.0);
  fuser.addFrame({a});
  fuser.addFrame({b});
  fuser.addFrame({c});
  const auto out = fuser.obstacles();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].obstacle.height, 14.0, 1e-12);
  EXPECT_TRUE(out[0].height_measured);
}

TEST(Fusion, RejectsBadConfigAndObservations) {
  FusionConfig cfg;
  cfg.min_observations = 0;
  EXPECT_THROW(ObstacleFuser{cfg}, gapf::InputError);  // a misuse at the constructor: the declared range
  ObstacleFuser fuser;
  auto bad = obsAt(ObstacleClass::Pole, 0, 0, 0.9, 0);
  bad.radius = -1;
  EXPECT_THROW(fuser.addFrame({bad}), std::invalid_argument);
}
