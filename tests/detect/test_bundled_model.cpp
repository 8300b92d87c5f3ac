// The bundled model (models/gapf-yolov8n.onnx, stock ultralytics layout) through the public API on
// OpenCV 4.6, and its boxes against an independent reference decode of the same tensor.
// GAPF_DETECT_MODEL=<path.onnx> runs the same checks on another stock-layout export.
#include "gapf/detect/detector.hpp"
#include "gapf/scene/synthetic_frame.hpp"
#include "greedy_nms.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <tuple>

using namespace gapf::detect;
namespace fs = std::filesystem;

namespace {

fs::path modelPath() {
  if (const char* env = std::getenv("GAPF_DETECT_MODEL"); env && *env) return env;
  return fs::path(GAPF_SOURCE_DIR) / "models" / "gapf-yolov8n.onnx";
}

// The model is part of the repository: its absence is a broken checkout, not a reason to skip.
class BundledModel : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(fs::exists(modelPath())) << "bundled model " << modelPath() << " is missing"; }
};

// Seeded synthetic frames in gapf::scene's default style (with pole bars).
using gapf::scene::syntheticFrame;

struct RefDet {
  double x1, y1, x2, y2, score;
  int cls;
};

// Straightforward second decode of a 1 x (64 + nc) x N raw-head tensor, in double precision, with
// its own anchor walk, letterbox inverse and greedy NMS.
std::vector<RefDet> referenceDecode(const cv::Mat& raw, int nc, cv::Size input, cv::Size frame, double conf,
                                    double iou_thr) {
  const int n = raw.size[2];
  const float* t = raw.ptr<float>();
  auto at = [&](int ch, int i) { return static_cast<double>(t[static_cast<std::size_t>(ch) * n + i]); };
  const double r = std::min(double(input.width) / frame.width, double(input.height) / frame.height);
  const double nw = std::round(frame.width * r), nh = std::round(frame.height * r);
  const double padx = std::round((input.width - nw) / 2 - 0.1), pady = std::round((input.height - nh) / 2 - 0.1);
  std::vector<RefDet> cand;
  int i = 0;
  for (int s : {8, 16, 32}) {
    for (int gy = 0; gy < input.height / s; ++gy) {
      for (int gx = 0; gx < input.width / s; ++gx, ++i) {
        int best = 0;
        for (int c = 1; c < nc; ++c) {
          if (at(64 + c, i) > at(64 + best, i)) best = c;
        }
        const double score = 1.0 / (1.0 + std::exp(-at(64 + best, i)));
        if (score <= conf) continue;
        double d[4];
        for (int side = 0; side < 4; ++side) {
          double z = 0, e = 0;
          for (int b = 0; b < 16; ++b) {
            const double w = std::exp(at(side * 16 + b, i));
            z += w;
            e += b * w;
          }
          d[side] = e / z;
        }
        const double ax = gx + 0.5, ay = gy + 0.5;
        cand.push_back({(ax - d[0]) * s, (ay - d[1]) * s, (ax + d[2]) * s, (ay + d[3]) * s, score, best});
      }
    }
  }
  EXPECT_EQ(i, n);
  std::stable_sort(cand.begin(), cand.end(), [](auto& a, auto& b) { return a.score > b.score; });
  auto iou = [](const RefDet& a, const RefDet& b) {
    const double ix = std::max(0.0, std::min(a.x2, b.x2) - std::max(a.x1, b.x1));
    const double iy = std::max(0.0, std::min(a.y2, b.y2) - std::max(a.y1, b.y1));
    const double u = (a.x2 - a.x1) * (a.y2 - a.y1) + (b.x2 - b.x1) * (b.y2 - b.y1) - ix * iy;
    return u > 0 ? ix * iy / u : 0.0;
  };
  std::vector<RefDet> keep =
      gapf::testing::greedyNms(cand, [&](const RefDet& a, const RefDet& b) { return b.cls == a.cls && iou(a, b) > iou_thr; });
  for (auto& k : keep) {  // to frame pixels, clipped
    k.x1 = std::clamp((k.x1 - padx) / r, 0.0, double(frame.width));
    k.x2 = std::clamp((k.x2 - padx) / r, 0.0, double(frame.width));
    k.y1 = std::clamp((k.y1 - pady) / r, 0.0, double(frame.height));
    k.y2 = std::clamp((k.y2 - pady) / r, 0.0, double(frame.height));
  }
  return keep;
}

// The score threshold that lets about `count` anchors through (a random-init model scores low, a
// trained one high: the comparison must have something to compare either way).
double thresholdForCount(const cv::Mat& raw, int nc, int count) {
  const int n = raw.size[2];
  const float* t = raw.ptr<float>();
  std::vector<double> best(n, -1e30);
  for (int c = 0; c < nc; ++c) {
    for (int i = 0; i < n; ++i) best[i] = std::max(best[i], double(t[static_cast<std::size_t>(64 + c) * n + i]));
  }
  std::nth_element(best.begin(), best.begin() + count, best.end(), std::greater<>());
  // Slightly below the count-th best, so that anchors tied with it (an untrained model scores whole
  // levels alike) pass as well.
  const double logit = best[count] - 1e-3;
  return std::min(0.25, 1.0 / (1.0 + std::exp(-logit)));
}

}  // namespace

TEST_F(BundledModel, LoadsThroughThePublicApiOnOpenCv46) {
  Detector d(modelPath());
  const auto& info = d.info();
  EXPECT_TRUE(info.cut) << "a stock export has the decode head, which must be cut for OpenCV 4.6";
  EXPECT_EQ(info.layout, HeadLayout::RawDfl);
  EXPECT_EQ(info.strides, (std::vector<int>{8, 16, 32}));
  EXPECT_EQ(info.num_anchors, anchorCount(info.input_size, {8, 16, 32}));
  ASSERT_EQ(info.num_classes, static_cast<int>(info.class_names.size()));
  for (const auto& name : info.class_names) {
    EXPECT_TRUE(d.classMap().map(name).has_value()) << "class '" << name << "' of the bundled model is not mapped";
  }
  const auto dets = d.detect(syntheticFrame({1280, 720}, 1));
  for (const auto& det : dets) {
    EXPECT_GE(det.box.x1, 0.f);
    EXPECT_LE(det.box.x2, 1280.f);
    EXPECT_LE(det.box.x1, det.box.x2);
    EXPECT_GE(det.score, d.config().conf_threshold);
    EXPECT_FALSE(det.discarded());
  }
}

TEST_F(BundledModel, BoxesEqualAnIndependentReferenceDecode) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const cv::Size frame_size = seed == 12 ? cv::Size(720, 1280) : cv::Size(1280, 720);
    const cv::Mat frame = syntheticFrame(frame_size, seed);
    Detector probe(modelPath());
    const int nc = probe.info().num_classes;
    const cv::Mat raw = probe.forwardRaw(frame);
    ASSERT_EQ(raw.dims, 3);
    ASSERT_EQ(raw.size[1], 64 + nc);

    DetectorConfig cfg;
    cfg.conf_threshold = static_cast<float>(thresholdForCount(raw, nc, 60));
    cfg.max_detections = 0;
    Detector d(modelPath(), {}, cfg);
    auto got = d.detect(frame);
    auto want = referenceDecode(raw, nc, d.info().input_size, frame_size, cfg.conf_threshold, cfg.iou_threshold);
    // Equal scores may come in either order (classes are suppressed separately): compare sorted.
    std::stable_sort(got.begin(), got.end(), [](const Detection& a, const Detection& b) {
      return std::tie(b.score, a.class_id, a.box.y1, a.box.x1) < std::tie(a.score, b.class_id, b.box.y1, b.box.x1);
    });
    std::stable_sort(want.begin(), want.end(), [](const RefDet& a, const RefDet& b) {
      const float sa = float(a.score), sb = float(b.score), ay = float(a.y1), by = float(b.y1), ax = float(a.x1),
                  bx = float(b.x1);
      return std::tie(sb, a.cls, ay, ax) < std::tie(sa, b.cls, by, bx);
    });
    ASSERT_FALSE(want.empty());
    ASSERT_EQ(got.size(), want.size()) << "seed " << seed << " conf " << cfg.conf_threshold;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].class_id, want[k].cls) << k;
      EXPECT_NEAR(got[k].score, want[k].score, 1e-5) << k;
      EXPECT_NEAR(got[k].box.x1, want[k].x1, 1e-2) << k;
      EXPECT_NEAR(got[k].box.y1, want[k].y1, 1e-2) << k;
      EXPECT_NEAR(got[k].box.x2, want[k].x2, 1e-2) << k;
      EXPECT_NEAR(got[k].box.y2, want[k].y2, 1e-2) << k;
    }
  }
}
