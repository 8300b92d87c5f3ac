// The bundled model on freshly rendered frames (a dataset seed never used in training: training
// used 1000, validation 900000): mAP@0.5 over the four classes, COCO-style 101-point
// interpolation, computed here independently of models/evaluate.py.
#include "gapf/detect/detector.hpp"
#include "gapf/scene/dataset.hpp"
#include "gapf/scene/render.hpp"
#include "gapf/scene/world.hpp"
#include "test_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include "gapf/scene/average_precision.hpp"

#include <cstdlib>
#include <filesystem>

using namespace gapf;
using gapf::scene::averagePrecision;
using gapf::scene::Scored;

namespace {

struct Scores {
  std::array<double, 4> ap{-1, -1, -1, -1};
  double map50 = 0.0;
  int classes = 0;
};

// The detector over 50 fresh frames, once per test binary.
const Scores& freshFrameScores() {
  static const Scores scores = [] {
    Scores out;
    const std::filesystem::path model = gapf::testing::testModelPath();
    detect::DetectorConfig dcfg;
    dcfg.conf_threshold = 0.001f;  // the whole precision-recall curve
    dcfg.max_detections = 300;
    const detect::Detector detector(model, detect::ClassMap{}, dcfg);
    scene::DatasetConfig cfg;
    cfg.seed = 424242;
    cfg.count = 50;
    cfg.size = 640;
    std::array<std::vector<Scored>, 4> dets;
    std::array<std::vector<std::vector<cv::Rect2d>>, 4> truth;
    for (auto& t : truth) t.resize(static_cast<size_t>(cfg.count));
    for (int i = 0; i < cfg.count; ++i) {
      const scene::SceneWorld world = scene::generateWorld(cfg.world, scene::datasetWorldSeed(cfg, i));
      const scene::FrameSample s = scene::sampleDatasetFrame(cfg, world, i);
      const scene::RenderedFrame frame = scene::render(world, s.K, s.T_W_C, s.render, s.frame_seed);
      // Through JPEG, as the dataset frames and real footage are.
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", frame.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
      const cv::Mat bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
      for (const auto& b : frame.boxes) truth[static_cast<size_t>(b.cls)][static_cast<size_t>(i)].push_back(b.box_px);
      for (const auto& d : detector.detect(bgr)) {
        if (d.discarded()) continue;
        dets[static_cast<size_t>(*d.obstacle_class)].push_back(
            {d.score, i, cv::Rect2d(d.box.x1, d.box.y1, d.box.x2 - d.box.x1, d.box.y2 - d.box.y1)});
      }
    }
    double sum = 0.0;
    std::string line;
    for (ObstacleClass c : kAllObstacleClasses) {
      const size_t k = static_cast<size_t>(c);
      out.ap[k] = averagePrecision(dets[k], truth[k]);
      if (out.ap[k] < 0) continue;
      sum += out.ap[k];
      ++out.classes;
      line += std::string(toString(c)) + " " + std::to_string(out.ap[k]).substr(0, 5) + "  ";
    }
    out.map50 = out.classes ? sum / out.classes : 0.0;
    std::printf("[ figures  ] %d fresh frames: mAP@0.5 %.3f (%s)\n", cfg.count, out.map50, line.c_str());
    return out;
  }();
  return scores;
}

}  // namespace

TEST(BundledModel, TreesAndBuildingsReachAp50Of0_6OnFreshFrames) {
  ASSERT_TRUE(std::filesystem::exists(std::filesystem::path(GAPF_SOURCE_DIR) / "models/gapf-yolov8n.onnx"));
  const Scores& s = freshFrameScores();
  EXPECT_EQ(s.classes, 4);  // every class occurs in the 50 frames
  EXPECT_GE(s.ap[static_cast<size_t>(ObstacleClass::Tree)], 0.6);
  EXPECT_GE(s.ap[static_cast<size_t>(ObstacleClass::Building)], 0.6);
}

// The bar over all four classes.
TEST(BundledModel, MapAtIoU50OnFreshRenderedFramesIsAtLeast0_6) {
  EXPECT_GE(freshFrameScores().map50, 0.6);
}
