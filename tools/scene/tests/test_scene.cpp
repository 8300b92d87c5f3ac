// Tests of the scene renderer: determinism, exact ground-truth boxes, occlusion, the planning
// ground truth, and the world.json adapter.
#include "gapf/scene/dataset.hpp"
#include "gapf/scene/formats.hpp"
#include "gapf/scene/render.hpp"
#include "gapf/scene/world.hpp"
#include "gapf/scene/world_json.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace gapf::scene {
namespace {

namespace fs = std::filesystem;

// Tests log at error level (like tests/support/test_main.cpp, which tools/ cannot link).
class QuietLogs : public ::testing::Environment {
 public:
  void SetUp() override { log::setLevel(log::Level::Error); }
};
[[maybe_unused]] ::testing::Environment* const kQuietLogs = ::testing::AddGlobalTestEnvironment(new QuietLogs);

SceneWorld emptyWorld() {
  SceneWorld w;
  w.area.min = Vec3(-50, -50, 0);
  w.area.max = Vec3(50, 50, 30);
  w.ground_look = 42;
  return w;
}

Building building(const char* id, const Vec3& centre_W, double size_x, double size_y, double height) {
  Building b;
  b.id = id;
  b.centre_W = centre_W;
  b.size_x = size_x, b.size_y = size_y, b.height = height;
  return b;
}
Pole pole(const char* id, const Vec3& base_W, double radius, double height) {
  Pole p;
  p.id = id;
  p.base_W = base_W;
  p.radius = radius, p.height = height;
  return p;
}

// Bounding box of projected points, in the renderer's continuous pixel coordinates.
cv::Rect2d projectedBox(const CameraIntrinsics& K, const Transform& T_W_C, const std::vector<Vec3>& pts_W) {
  const Transform T_C_W = T_W_C.inverse();
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (const auto& p : pts_W) {
    const auto px = K.project(T_C_W * p);
    EXPECT_TRUE(px.has_value());
    u0 = std::min(u0, px->x()), u1 = std::max(u1, px->x());
    v0 = std::min(v0, px->y()), v1 = std::max(v1, px->y());
  }
  return {u0, v0, u1 - u0, v1 - v0};
}

const GtBox* findBox(const std::vector<GtBox>& boxes, const std::string& id) {
  for (const auto& b : boxes)
    if (b.object_id == id) return &b;
  return nullptr;
}

// A frame of `w` from a camera looking straight down from `altitude_m` above the origin.
struct NadirShot {
  CameraIntrinsics K;
  Transform T_W_C;
  RenderedFrame frame;
};
NadirShot renderNadir(const SceneWorld& w, int width, int height, double hfov_deg, double altitude_m,
                      double heading_deg = 0.0) {
  NadirShot s{CameraIntrinsics::fromHorizontalFov(width, height, hfov_deg),
              cameraPose(Vec3(0, 0, altitude_m), heading_deg, -90, 0), {}};
  s.frame = render(w, s.K, s.T_W_C, RenderConfig{}, 1);
  return s;
}

// The frame's box of object `id`, which must carry class `cls` (nullptr, and a failure, if none).
const GtBox* boxOf(const RenderedFrame& r, const std::string& id, ObstacleClass cls) {
  const GtBox* b = findBox(r.boxes, id);
  EXPECT_NE(b, nullptr) << id << " has no box";
  if (b != nullptr) EXPECT_EQ(b->cls, cls) << id;
  return b;
}

void expectBoxNear(const cv::Rect2d& got, const cv::Rect2d& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.x + got.width, want.x + want.width, tol);
  EXPECT_NEAR(got.y + got.height, want.y + want.height, tol);
}

TEST(Render, SameSeedSameBytesDifferentSeedDifferentNoise) {
  const SceneWorld w = generateWorld(WorldGenConfig{}, 7);
  const auto K = CameraIntrinsics::fromHorizontalFov(320, 240, 70);
  const auto T = cameraPose(Vec3(5, -30, 35), 10, -60, 0);
  RenderConfig rc;
  rc.noise_sigma = 3.0;
  rc.blur_sigma_px = 0.5;
  const RenderedFrame a = render(w, K, T, rc, 123);
  const RenderedFrame b = render(w, K, T, rc, 123);
  const RenderedFrame c = render(w, K, T, rc, 124);
  ASSERT_EQ(a.bgr.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_L1), 0.0);
  rc.threads = 3;  // shading split over threads gives the same bytes
  EXPECT_EQ(cv::norm(a.bgr, render(w, K, T, rc, 123).bgr, cv::NORM_INF), 0.0);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t i = 0; i < a.boxes.size(); ++i) EXPECT_EQ(a.boxes[i].box_px, b.boxes[i].box_px);
}

TEST(World, GenerationIsSeededAndHasEveryClass) {
  const SceneWorld a = generateWorld(WorldGenConfig{}, 99), b = generateWorld(WorldGenConfig{}, 99);
  EXPECT_EQ(worldToJson(a), worldToJson(b));
  EXPECT_NE(worldToJson(a), worldToJson(generateWorld(WorldGenConfig{}, 100)));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SceneWorld w = generateWorld(WorldGenConfig{}, seed);
    EXPECT_FALSE(w.trees.empty()) << seed;
    EXPECT_FALSE(w.poles.empty()) << seed;
    EXPECT_FALSE(w.signs.empty()) << seed;
    EXPECT_FALSE(w.buildings.empty()) << seed;
    EXPECT_NO_THROW(validate(w));
    // Buildings do not overlap one another.
    for (size_t i = 0; i < w.buildings.size(); ++i)
      for (size_t j = i + 1; j < w.buildings.size(); ++j) {
        const auto& p = w.buildings[i];
        const auto& q = w.buildings[j];
        const bool apart = std::abs(p.centre_W.x() - q.centre_W.x()) >= 0.5 * (p.size_x + q.size_x) ||
                           std::abs(p.centre_W.y() - q.centre_W.y()) >= 0.5 * (p.size_y + q.size_y);
        EXPECT_TRUE(apart) << p.id << " overlaps " << q.id;
      }
  }
}

TEST(Render, NadirBuildingBoxEqualsProjectedExtent) {
  SceneWorld w = emptyWorld();
  const Building b = building("B0", Vec3(6, 4, 0), 6.0, 5.0, 9.0);  // small: no roof units, the box is exact
  w.buildings.push_back(b);
  const auto K = CameraIntrinsics::fromHorizontalFov(640, 640, 70);
  const auto T = cameraPose(Vec3(0, 0, 50), 0, -90, 0);
  std::vector<Vec3> corners;
  for (int k = 0; k < 8; ++k)
    corners.emplace_back(b.centre_W.x() + ((k & 1) ? 3.0 : -3.0), b.centre_W.y() + ((k & 2) ? 2.5 : -2.5),
                         (k & 4) ? 9.0 : 0.0);
  for (int ss : {1, 2}) {
    RenderConfig rc;
    rc.supersample = ss;
    const RenderedFrame r = render(w, K, T, rc, 1);
    const GtBox* got = boxOf(r, "B0", ObstacleClass::Building);
    ASSERT_NE(got, nullptr);
    expectBoxNear(got->box_px, projectedBox(K, T, corners), ss == 1 ? 1.0 : 0.6);
    EXPECT_NEAR(got->visible_fraction, 1.0, 1e-9);
  }
}

TEST(Render, NadirPoleAndSignBoxesEqualProjectedExtent) {
  SceneWorld w = emptyWorld();
  const Pole p = pole("P0", Vec3(-8, 5, 0), 0.3, 12.0);
  w.poles.push_back(p);
  const NadirShot shot = renderNadir(w, 640, 480, 70, 40, 30);
  const GtBox* got = boxOf(shot.frame, "P0", ObstacleClass::Pole);
  ASSERT_NE(got, nullptr);
  std::vector<Vec3> rim;
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    for (double z : {0.0, p.height}) rim.emplace_back(p.base_W.x() + p.radius * std::cos(a), p.base_W.y() + p.radius * std::sin(a), z);
  }
  const cv::Rect2d want = projectedBox(shot.K, shot.T_W_C, rim);
  expectBoxNear(got->box_px, want, 1.5);
  // A pole seen from above off-centre is a long thin streak pointing away from the nadir point.
  EXPECT_GT(std::max(want.width, want.height), 8.0);
}

TEST(Render, TreeBoxLiesWithinTheProjectedCanopySphere) {
  SceneWorld w = emptyWorld();
  Tree t;
  t.id = "T0";
  t.base_W = Vec3(0, 0, 0);
  t.canopy_radius = 3.0, t.trunk_height = 2.0, t.trunk_radius = 0.25;
  t.look = 5;
  w.trees.push_back(t);
  const NadirShot shot = renderNadir(w, 640, 640, 70, 45);
  const GtBox* got = boxOf(shot.frame, "T0", ObstacleClass::Tree);
  ASSERT_NE(got, nullptr);
  // Sphere straight below: its outline is a circle of angular radius asin(R / distance).
  const double dist = 45.0 - t.canopyCentre().z();
  const double radius_px = shot.K.fx * std::tan(std::asin(t.canopy_radius / dist));
  EXPECT_LE(got->box_px.width, 2 * radius_px + 1.5);
  EXPECT_GE(got->box_px.width, 0.85 * 2 * radius_px);  // the lobes reach near the bounding sphere
  EXPECT_NEAR(got->box_px.x + 0.5 * got->box_px.width, 320.0, 0.15 * radius_px);
}

TEST(Render, OccludedObjectIsDropped) {
  SceneWorld w = emptyWorld();
  Sign s;
  s.id = "S0";
  s.base_W = Vec3(0, 10, 0);
  s.height = 3.5, s.plate_w = 1.5, s.plate_h = 1.0, s.heading_deg = 180;
  w.signs.push_back(s);
  const auto K = CameraIntrinsics::fromHorizontalFov(640, 480, 60);
  const auto T = cameraPose(Vec3(0, -40, 12), 0, -15, 0);  // looking north, low
  const RenderedFrame open = render(w, K, T, RenderConfig{}, 1);
  ASSERT_NE(findBox(open.boxes, "S0"), nullptr) << "the sign must be visible without the wall";
  EXPECT_EQ(findBox(open.boxes, "S0")->cls, ObstacleClass::Sign);
  w.buildings.push_back(building("B0", Vec3(0, 0, 0), 12, 4, 10));
  const RenderedFrame hidden = render(w, K, T, RenderConfig{}, 1);
  EXPECT_NE(findBox(hidden.boxes, "B0"), nullptr);
  EXPECT_EQ(findBox(hidden.boxes, "S0"), nullptr);
}

TEST(Render, TruncatedAndTinyObjectsAreDropped) {
  SceneWorld w = emptyWorld();
  // Only a sliver of the building is inside the right image edge.
  const auto K = CameraIntrinsics::fromHorizontalFov(640, 640, 70);
  const double half_width_m = 50.0 * std::tan(35.0 * M_PI / 180.0);
  w.buildings.push_back(building("B0", Vec3(half_width_m + 2.5, 0, 0), 6, 5, 4));
  w.poles.push_back(pole("P0", Vec3(0, 0, 0), 0.05, 0.5));  // a speck from 50 m
  const auto T = cameraPose(Vec3(0, 0, 50), 0, -90, 0);
  const RenderedFrame r = render(w, K, T, RenderConfig{}, 1);
  EXPECT_EQ(findBox(r.boxes, "B0"), nullptr);
  EXPECT_NE(findBox(r.dropped, "B0"), nullptr);
  EXPECT_EQ(findBox(r.boxes, "P0"), nullptr);
}

TEST(World, ToObstaclesGivesClassesShapesAndExtents) {
  SceneWorld w = emptyWorld();
  Tree t;
  t.id = "T0";
  t.base_W = Vec3(1, 2, 0);
  t.canopy_radius = 2.0, t.trunk_height = 3.0;
  w.trees.push_back(t);
  w.poles.push_back(pole("P0", Vec3(5, 5, 0), 0.25, 9));
  Sign s;
  s.id = "S0";
  s.base_W = Vec3(-5, 5, 0), s.plate_w = 1.2, s.height = 3.5, s.pole_radius = 0.05;
  w.signs.push_back(s);
  w.buildings.push_back(building("B0", Vec3(10, -10, 0), 8, 6, 7));
  Car c;
  c.id = "V0";
  w.cars.push_back(c);
  const auto obs = toObstacles(w);
  ASSERT_EQ(obs.size(), 4u);  // cars are not obstacles
  EXPECT_EQ(obs[0].shape, gapf::Shape::Sphere);
  EXPECT_EQ(obs[0].cls, ObstacleClass::Tree);
  EXPECT_TRUE(obs[0].p_W.isApprox(Vec3(1, 2, 5)));
  EXPECT_DOUBLE_EQ(obs[0].radius, 2.0);
  EXPECT_EQ(obs[1].shape, gapf::Shape::Column);
  EXPECT_EQ(obs[1].cls, ObstacleClass::Pole);
  EXPECT_DOUBLE_EQ(obs[1].height, 9.0);
  EXPECT_DOUBLE_EQ(obs[1].radius, 0.25);
  EXPECT_EQ(obs[2].shape, gapf::Shape::Column);
  EXPECT_EQ(obs[2].cls, ObstacleClass::Sign);
  EXPECT_GE(obs[2].radius, 0.6);  // the plate, not the thin post, sets the radius
  EXPECT_LT(obs[2].radius, 0.7);
  EXPECT_EQ(obs[3].shape, gapf::Shape::Box);
  EXPECT_EQ(obs[3].cls, ObstacleClass::Building);
  EXPECT_TRUE(obs[3].p_W.isApprox(Vec3(10, -10, 3.5)));
  EXPECT_TRUE(obs[3].half_extents.isApprox(Vec3(4, 3, 3.5)));
  for (const auto& o : obs) {
    EXPECT_DOUBLE_EQ(o.confidence, 1.0);
    EXPECT_NO_THROW(gapf::validate(o));
  }
}

TEST(WorldJson, RoundTripKeepsEveryField) {
  const SceneWorld w = generateWorld(WorldGenConfig{}, 31);
  const fs::path path = fs::path(GAPF_SCENE_TEST_TMP) / "roundtrip" / "world.json";
  saveWorld(path, w);
  const SceneWorld back = loadWorld(path);
  EXPECT_EQ(worldToJson(back), worldToJson(w));
  ASSERT_EQ(back.trees.size(), w.trees.size());
  EXPECT_EQ(back.trees[0].look, w.trees[0].look);
  EXPECT_DOUBLE_EQ(back.trees[0].canopy_radius, w.trees[0].canopy_radius);
  // Same world from file -> same pixels.
  const auto K = CameraIntrinsics::fromHorizontalFov(160, 120, 70);
  const auto T = cameraPose(Vec3(0, 0, 40), 0, -80, 0);
  EXPECT_EQ(cv::norm(render(w, K, T, {}, 1).bgr, render(back, K, T, {}, 1).bgr, cv::NORM_INF), 0.0);
}

std::string errorOf(const nlohmann::json& j) {
  try {
    worldFromJson(j, "w.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(WorldJson, BadFieldIsNamed) {
  const nlohmann::json good = worldToJson(generateWorld(WorldGenConfig{}, 5));
  nlohmann::json j = good;
  j["trees"][1]["canopy_radius"] = -1.0;
  EXPECT_NE(errorOf(j).find("w.json: trees[1].canopy_radius"), std::string::npos) << errorOf(j);
  j = good;
  j["poles"][0].erase("height");
  EXPECT_NE(errorOf(j).find("poles[0].height: missing"), std::string::npos) << errorOf(j);
  j = good;
  j["buildings"][0]["size_x"] = "big";
  EXPECT_NE(errorOf(j).find("buildings[0].size_x: expected a number"), std::string::npos) << errorOf(j);
  j = good;
  j["buildings"][0]["roof"] = "dome";
  EXPECT_NE(errorOf(j).find("buildings[0].roof"), std::string::npos) << errorOf(j);
  j = good;
  j["signs"][0]["base"] = {1, 2};
  EXPECT_NE(errorOf(j).find("signs[0].base: expected [x, y, z]"), std::string::npos) << errorOf(j);
  j = good;
  j["signs"][1]["id"] = j["poles"][0]["id"];
  EXPECT_NE(errorOf(j).find("signs[1].id"), std::string::npos) << errorOf(j);
  j = good;
  j.erase("area");
  EXPECT_NE(errorOf(j).find("area: missing"), std::string::npos) << errorOf(j);
  EXPECT_EQ(errorOf(good), "");
  const fs::path broken = fs::path(GAPF_SCENE_TEST_TMP) / "broken.json";
  writeFileAtomically(broken, "{\"area\": ");
  EXPECT_THROW(loadWorld(broken), std::invalid_argument);
}

TEST(Formats, YoloLabelsAreNormalisedAndClipped) {
  GtBox a;
  a.cls = ObstacleClass::Sign;
  a.box_px = cv::Rect2d(100, 50, 20, 40);
  GtBox b;
  b.cls = ObstacleClass::Building;
  b.box_px = cv::Rect2d(-10, 400, 60, 100);  // clipped to [0, 50] x [400, 480]
  std::istringstream in(yoloLabels({a, b}, 640, 480));
  int cls;
  double cx, cy, w, h;
  ASSERT_TRUE(in >> cls >> cx >> cy >> w >> h);
  EXPECT_EQ(cls, 2);
  EXPECT_NEAR(cx, 110.0 / 640, 1e-6);
  EXPECT_NEAR(cy, 70.0 / 480, 1e-6);
  EXPECT_NEAR(w, 20.0 / 640, 1e-6);
  EXPECT_NEAR(h, 40.0 / 480, 1e-6);
  ASSERT_TRUE(in >> cls >> cx >> cy >> w >> h);
  EXPECT_EQ(cls, 3);
  EXPECT_NEAR(cx, 25.0 / 640, 1e-6);
  EXPECT_NEAR(w, 50.0 / 640, 1e-6);
  EXPECT_NEAR(h, 80.0 / 480, 1e-6);
}

// `cfg` with a fresh output folder `name` and these settings, written.
DatasetConfig writtenDataset(DatasetConfig cfg, const std::string& name, int count, std::uint64_t seed, int size,
                             int world_per_frames) {
  cfg.out = fs::path(GAPF_SCENE_TEST_TMP) / name;
  fs::remove_all(cfg.out);
  cfg.count = count;
  cfg.seed = seed;
  cfg.size = size;
  cfg.world_per_frames = world_per_frames;
  writeDataset(cfg);
  return cfg;
}

// Every line of a YOLO label file: a class of the four, a box of positive size inside the frame.
void expectValidLabels(const fs::path& file) {
  std::istringstream labels(readFile(file));
  int cls;
  double cx, cy, w, h;
  while (labels >> cls >> cx >> cy >> w >> h) {
    EXPECT_GE(cls, 0) << file;
    EXPECT_LE(cls, 3) << file;
    EXPECT_GT(w, 0.0) << file;
    EXPECT_GT(h, 0.0) << file;
    EXPECT_LE(cx + 0.5 * w, 1.0 + 1e-6) << file;
    EXPECT_LE(cy + 0.5 * h, 1.0 + 1e-6) << file;
  }
}

TEST(Dataset, WritesLabelsResumesAndRegeneratesAnyFrameAlone) {
  const DatasetConfig cfg = writtenDataset(DatasetConfig{}, "dataset", 3, 11, 128, 2);
  for (int i = 0; i < 3; ++i) {
    const std::string stem = "00000" + std::to_string(i);
    ASSERT_TRUE(fs::exists(cfg.out / "images" / (stem + ".jpg")));
    expectValidLabels(cfg.out / "labels" / (stem + ".txt"));
  }
  std::istringstream jsonl(readFile(cfg.out / "boxes.jsonl"));
  std::string line;
  int lines = 0;
  while (std::getline(jsonl, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("index").get<int>(), lines);
    ++lines;
  }
  EXPECT_EQ(lines, 3);
  EXPECT_EQ(readFile(cfg.out / "classes.txt"), "tree\npole\nsign\nbuilding\n");

  // Resume: an existing frame is kept; a deleted one is made again, byte-identical.
  const std::string frame1 = readFile(cfg.out / "images" / "000001.jpg");
  const auto t0 = fs::last_write_time(cfg.out / "images" / "000000.jpg");
  fs::remove(cfg.out / "labels" / "000001.txt");
  fs::remove(cfg.out / "images" / "000001.jpg");
  writeDataset(cfg);
  EXPECT_EQ(fs::last_write_time(cfg.out / "images" / "000000.jpg"), t0);
  EXPECT_EQ(readFile(cfg.out / "images" / "000001.jpg"), frame1);
  // Frames 0 and 1 share a world, frame 2 has another.
  EXPECT_EQ(datasetWorldSeed(cfg, 0), datasetWorldSeed(cfg, 1));
  EXPECT_NE(datasetWorldSeed(cfg, 1), datasetWorldSeed(cfg, 2));
}

TEST(Sequence, WritesPosesCameraTelemetryAndGroundTruth) {
  SequenceConfig cfg;
  cfg.out = fs::path(GAPF_SCENE_TEST_TMP) / "sequence";
  fs::remove_all(cfg.out);
  cfg.frames = 3;
  cfg.width = 160, cfg.height = 120;
  cfg.supersample = 1;
  cfg.fps = 2.0, cfg.speed = 5.0, cfg.heading_deg = 90.0, cfg.altitude = 30.0, cfg.pitch_deg = -90.0;
  writeSequence(cfg);
  for (const char* f : {"frames/frame_0000.jpg", "frames/frame_0002.jpg", "camera.json", "world.json",
                        "gt_boxes.jsonl", "telemetry.srt", "obstacles.json"})
    EXPECT_TRUE(fs::exists(cfg.out / f)) << f;
  std::istringstream poses(readFile(cfg.out / "poses.jsonl"));
  std::string line;
  std::vector<nlohmann::json> p;
  while (std::getline(poses, line)) p.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1]["frame"], "frame_0001.jpg");
  EXPECT_DOUBLE_EQ(p[1]["t"].get<double>(), 0.5);
  // Flying east at 5 m/s: 2.5 m per frame along x, constant y and z.
  EXPECT_NEAR(p[1]["enu"][0].get<double>() - p[0]["enu"][0].get<double>(), 2.5, 1e-9);
  EXPECT_NEAR(p[1]["enu"][1].get<double>(), p[0]["enu"][1].get<double>(), 1e-9);
  EXPECT_NEAR(p[0]["enu"][2].get<double>(), 30.0, 1e-9);
  EXPECT_GT(p[1]["lon"].get<double>(), p[0]["lon"].get<double>());
  EXPECT_NEAR(p[0]["lat"].get<double>(), cfg.home_lat, 1e-3);
  EXPECT_NEAR(p[0]["alt"].get<double>(), cfg.home_alt + 30.0, 0.1);
  const auto K = cameraFromJson(nlohmann::json::parse(readFile(cfg.out / "camera.json")));
  EXPECT_EQ(K.width, 160);
  const std::string srt = readFile(cfg.out / "telemetry.srt");
  EXPECT_NE(srt.find("00:00:00,500 --> 00:00:01,000"), std::string::npos);
  EXPECT_NE(srt.find("[rel_alt: 30.000 abs_alt: 518.000]"), std::string::npos) << srt.substr(0, 400);
  EXPECT_NE(srt.find("gb_pitch: -90.0"), std::string::npos);
  EXPECT_EQ(loadWorld(cfg.out / "world.json").buildings.size(),
            generateWorld(cfg.world, deriveSeed(cfg.seed, 0)).buildings.size());
}


// ---- town worlds and the real-photo look ---------------------------------------------------------

TEST(World, TownWorldsAreSeededValidAndHoldDistractors) {
  const WorldGenConfig cfg = townWorldGenConfig();
  EXPECT_EQ(worldToJson(generateWorld(cfg, 5)), worldToJson(generateWorld(cfg, 5)));
  size_t buses = 0, people = 0, big = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const SceneWorld w = generateWorld(cfg, seed);
    EXPECT_NO_THROW(validate(w)) << seed;
    EXPECT_FALSE(w.trees.empty()) << seed;
    EXPECT_FALSE(w.poles.empty()) << seed;
    EXPECT_FALSE(w.buildings.empty()) << seed;
    for (const auto& c : w.cars) {
      buses += c.length > 8.0;
      people += c.length < 1.2;
    }
    for (size_t i = 0; i < w.buildings.size(); ++i) {
      const auto& p = w.buildings[i];
      big += std::max(p.size_x, p.size_y) > 30.0;
      for (size_t j = i + 1; j < w.buildings.size(); ++j) {
        const auto& q = w.buildings[j];
        EXPECT_TRUE(std::abs(p.centre_W.x() - q.centre_W.x()) >= 0.5 * (p.size_x + q.size_x) ||
                    std::abs(p.centre_W.y() - q.centre_W.y()) >= 0.5 * (p.size_y + q.size_y))
            << p.id << " overlaps " << q.id;
      }
    }
  }
  EXPECT_GT(buses, 0u);
  EXPECT_GT(people, 10u);
  EXPECT_GT(big, 0u);  // blocks and halls of real size
  // Buses and people belong to the town layout: the classic generator ignores them.
  WorldGenConfig classic;
  classic.max_buses = 4, classic.max_people = 10;
  EXPECT_EQ(worldToJson(generateWorld(classic, 7)), worldToJson(generateWorld(WorldGenConfig{}, 7)));
}

TEST(Render, RealLookIsSeededAndKeepsTreeBoxesInsideTheCanopySphere) {
  RenderConfig rc;
  rc.realistic = true;
  const auto K = CameraIntrinsics::fromHorizontalFov(320, 320, 70);
  const auto T = cameraPose(Vec3(0, 0, 45), 0, -90, 0);
  int thin = 0;
  for (std::uint64_t look = 1; look <= 12; ++look) {
    SceneWorld w = emptyWorld();
    Tree t;
    t.id = "T0";
    t.canopy_radius = 3.0, t.trunk_height = 2.0, t.trunk_radius = 0.25;
    t.look = look;
    w.trees.push_back(t);
    const RenderedFrame r = render(w, K, T, rc, 1);
    const GtBox* got = boxOf(r, "T0", ObstacleClass::Tree);
    ASSERT_NE(got, nullptr) << look;
    const double dist = 45.0 - t.canopyCentre().z();
    const double radius_px = K.fx * std::tan(std::asin(t.canopy_radius / dist));
    EXPECT_LE(got->box_px.width, 2 * radius_px + 1.5) << look;
    EXPECT_GE(got->box_px.width, 0.4 * 2 * radius_px) << look;  // a conifer: widest lobe 0.55 R, ragged edge
    // Leafless crowns and gaps: the ground shows through part of the box.
    thin += got->visible_pixels < 0.6 * got->box_px.area();
  }
  EXPECT_GT(thin, 0);
  const SceneWorld w = generateWorld(townWorldGenConfig(), 3);
  const auto T2 = cameraPose(Vec3(0, -60, 70), 0, -50, 0);
  const RenderedFrame a = render(w, K, T2, rc, 9), b = render(w, K, T2, rc, 9);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  rc.threads = 3;
  EXPECT_EQ(cv::norm(a.bgr, render(w, K, T2, rc, 9).bgr, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, render(w, K, T2, RenderConfig{}, 9).bgr, cv::NORM_L1), 0.0);  // another look
}

TEST(Render, RealLookBusesAndPeopleGiveNoBoxAndArmsBelongToTheirPole) {
  SceneWorld w = emptyWorld();
  Car bus;
  bus.id = "V0";
  bus.centre_W = Vec3(-8, 0, 0);
  bus.length = 12.0, bus.width = 2.5, bus.height = 3.2;
  Car person;
  person.id = "V1";
  person.centre_W = Vec3(6, 6, 0);
  person.length = 0.5, person.width = 0.4, person.height = 1.8;
  w.cars = {bus, person};
  for (std::uint64_t look = 1; look <= 10; ++look) w.poles.push_back(pole(("P" + std::to_string(look)).c_str(), Vec3(-20.0 + 4.0 * look, -12, 0), 0.15, 9.0));
  for (std::uint64_t k = 0; k < w.poles.size(); ++k) w.poles[k].look = k + 1;
  RenderConfig rc;
  rc.realistic = true;
  const auto K = CameraIntrinsics::fromHorizontalFov(640, 640, 70);
  const auto T = cameraPose(Vec3(0, 0, 40), 0, -90, 0);
  const RenderedFrame r = render(w, K, T, rc, 1);
  EXPECT_EQ(findBox(r.boxes, "V0"), nullptr);
  EXPECT_EQ(findBox(r.boxes, "V1"), nullptr);
  int wide = 0;
  for (const auto& p : w.poles) {
    const GtBox* got = boxOf(r, p.id, ObstacleClass::Pole);
    ASSERT_NE(got, nullptr);
    // The box holds the pole's foot, and an arm widens some boxes beyond the bare column.
    const cv::Rect2d foot = projectedBox(K, T, {p.base_W});
    EXPECT_TRUE(got->box_px.contains(cv::Point2d(foot.x, foot.y)) ||
                std::abs(got->box_px.x - foot.x) < 1.5 || std::abs(got->box_px.br().x - foot.x) < 1.5)
        << p.id;
    const cv::Rect2d bare = renderNadir([&] { SceneWorld v = emptyWorld(); v.poles = {p}; return v; }(), 640, 640, 70, 40)
                                .frame.boxes.at(0).box_px;
    wide += got->box_px.area() > 1.5 * bare.area();
  }
  EXPECT_GT(wide, 0);
}

TEST(Dataset, RealStyleWritesDronePhotoAspectsAndValidLabels) {
  const DatasetConfig cfg = writtenDataset(realStyle(DatasetConfig{}), "dataset-real", 6, 21, 160, 3);
  std::set<int> heights;
  for (int i = 0; i < cfg.count; ++i) {
    const std::string stem = "00000" + std::to_string(i);
    const cv::Mat img = cv::imread((cfg.out / "images" / (stem + ".jpg")).string());
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.cols, 160);
    heights.insert(img.rows);
    expectValidLabels(cfg.out / "labels" / (stem + ".txt"));
  }
  EXPECT_GT(heights.size(), 1u);  // 16:9, 4:3 and square frames
  EXPECT_NE(readFile(cfg.out / "dataset.json").find("\"style\": \"real\""), std::string::npos);
}

}  // namespace
}  // namespace gapf::scene
