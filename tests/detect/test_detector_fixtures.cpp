// The detector on the tiny fixtures: the stock-layout head is cut and decoded exactly as torch decodes
// it, a model that ends at the raw head and a decoded-output model load too, boxes come back in frame
// pixels, and concurrent calls are safe.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/nms.hpp"

#include "detect_test_util.hpp"
#include "greedy_nms.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <thread>

using namespace gapf::detect;
using gapf::ObstacleClass;
using gapf::detect::testing::boxNear;
using gapf::detect::testing::fixture;
using gapf::detect::testing::testFrameBgr;

TEST(StockFixture, Opset12IsCutAndLoads) {
  Detector d(fixture("stock_tiny_op12.onnx"));
  const auto& info = d.info();
  EXPECT_TRUE(info.cut);
  EXPECT_EQ(info.layout, HeadLayout::RawDfl);
  EXPECT_EQ(info.input_size, cv::Size(64, 64));
  EXPECT_EQ(info.num_classes, 2);
  EXPECT_EQ(info.num_anchors, 84);
  EXPECT_EQ(info.strides, (std::vector<int>{8, 16, 32}));
  EXPECT_EQ(info.class_names, (std::vector<std::string>{"tree", "pole"}));
  EXPECT_EQ(info.opset, 12);
  const cv::Mat raw = d.forwardRaw(testFrameBgr(64, 64));
  ASSERT_EQ(raw.dims, 3);
  EXPECT_EQ(raw.size[1], 66);
  EXPECT_EQ(raw.size[2], 84);
}

// torch's own output0 (decode head included) for the same frame is the reference.
TEST(StockFixture, Opset17DecodeEqualsTorchOutput0) {
  std::ifstream in(fixture("stock_tiny_op17.expected.json"));
  ASSERT_TRUE(in) << "missing expected output";
  const auto ref = nlohmann::json::parse(in);
  const auto& out0 = ref["output0"];
  ASSERT_EQ(out0.size(), 6u);
  const int n = static_cast<int>(out0[0].size());

  DetectorConfig cfg;
  cfg.conf_threshold = 0.f;  // every anchor
  Detector d(fixture("stock_tiny_op17.onnx"), {}, cfg);
  ASSERT_EQ(d.info().input_size, cv::Size(96, 64));
  ASSERT_EQ(d.info().num_anchors, n);
  EXPECT_EQ(d.info().opset, 17);
  const cv::Mat frame = testFrameBgr(64, 96);
  const cv::Mat raw = d.forwardRaw(frame);
  const AnchorGrid grid = makeAnchorGrid(d.info().input_size, d.info().strides);
  const auto cands = decodeRawHead(raw.ptr<float>(), 2, grid, 0.f);
  ASSERT_EQ(static_cast<int>(cands.size()), n);
  int high = 0;
  for (int i = 0; i < n; ++i) {
    const auto& c = cands[i];
    ASSERT_EQ(c.anchor, i);
    const float cx = out0[0][i], cy = out0[1][i], w = out0[2][i], h = out0[3][i];
    const float s0 = out0[4][i], s1 = out0[5][i];
    EXPECT_NEAR((c.box.x1 + c.box.x2) / 2, cx, 2e-3f + 1e-4f * std::abs(cx)) << "anchor " << i;
    EXPECT_NEAR((c.box.y1 + c.box.y2) / 2, cy, 2e-3f + 1e-4f * std::abs(cy)) << "anchor " << i;
    EXPECT_NEAR(c.box.width(), w, 2e-3f + 1e-4f * w) << "anchor " << i;
    EXPECT_NEAR(c.box.height(), h, 2e-3f + 1e-4f * h) << "anchor " << i;
    EXPECT_NEAR(c.score, std::max(s0, s1), 1e-4f) << "anchor " << i;
    if (std::abs(s0 - s1) > 1e-3f) {
      EXPECT_EQ(c.class_id, s0 > s1 ? 0 : 1) << "anchor " << i;
    }
    high += std::max(s0, s1) > 0.25f;
  }
  // The fixture is only a meaningful check if some anchors pass a normal threshold and some not.
  EXPECT_GT(high, 5);
  EXPECT_LT(high, n - 5);

  // The whole detect() path at conf 0.25 on the same frame (input size = frame size: no letterbox
  // scaling) against torch's boxes through a brute-force class-aware NMS.
  DetectorConfig cfg25;
  Detector d25(fixture("stock_tiny_op17.onnx"), {}, cfg25);
  const auto dets = d25.detect(frame);
  std::vector<Candidate> ref_c;
  for (int i = 0; i < n; ++i) {
    const float s0 = out0[4][i], s1 = out0[5][i];
    const float s = std::max(s0, s1);
    if (s <= 0.25f) continue;
    const float cx = out0[0][i], cy = out0[1][i], w = out0[2][i], h = out0[3][i];
    Candidate c;
    c.box = {cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2};
    c.score = s;
    c.class_id = s0 >= s1 ? 0 : 1;
    ref_c.push_back(c);
  }
  std::stable_sort(ref_c.begin(), ref_c.end(), [](auto& a, auto& b) { return a.score > b.score; });
  const std::vector<Candidate> ref_keep = gapf::testing::greedyNms(
      ref_c, [](const Candidate& a, const Candidate& b) { return b.class_id == a.class_id && iou(a.box, b.box) > 0.45f; });
  ASSERT_EQ(dets.size(), ref_keep.size());
  ASSERT_FALSE(dets.empty());
  for (std::size_t k = 0; k < dets.size(); ++k) {
    const auto& r = ref_keep[k];
    EXPECT_EQ(dets[k].class_id, r.class_id);
    EXPECT_NEAR(dets[k].score, r.score, 1e-4f);
    EXPECT_TRUE(boxNear(dets[k].box, std::clamp(r.box.x1, 0.f, 96.f), std::clamp(r.box.y1, 0.f, 64.f),
                        std::clamp(r.box.x2, 0.f, 96.f), std::clamp(r.box.y2, 0.f, 64.f), 5e-3f))
        << k;
    EXPECT_EQ(dets[k].class_name, r.class_id == 0 ? "tree" : "pole");
    EXPECT_EQ(dets[k].obstacle_class, r.class_id == 0 ? ObstacleClass::Tree : ObstacleClass::Pole);
  }
}

TEST(RawHeadFixture, LoadsUncutAndMatchesTheCutStockModel) {
  Detector raw(fixture("raw_head.onnx"));
  EXPECT_FALSE(raw.info().cut);
  EXPECT_EQ(raw.info().layout, HeadLayout::RawDfl);
  EXPECT_EQ(raw.info().num_classes, 2);
  Detector stock(fixture("stock_tiny_op12.onnx"));  // same weights (same seed and size)
  const cv::Mat frame = testFrameBgr(64, 64);
  const cv::Mat a = raw.forwardRaw(frame), b = stock.forwardRaw(frame);
  ASSERT_EQ(a.total(), b.total());
  EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-5);
  const auto da = raw.detect(frame), db = stock.detect(frame);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t k = 0; k < da.size(); ++k) EXPECT_FLOAT_EQ(da[k].box.x1, db[k].box.x1);
}

TEST(DecodedFixture, BoxesMapBackToFramePixels) {
  Detector d(fixture("decoded_simple.onnx"));
  EXPECT_FALSE(d.info().cut);
  EXPECT_EQ(d.info().layout, HeadLayout::Decoded);
  // Every anchor: centre (32, 24), 16 x 8 input px, tree 0.9, pole 0.2 -> one tree after NMS.
  auto dets = d.detect(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(50)));
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].class_name, "tree");
  EXPECT_EQ(dets[0].obstacle_class, ObstacleClass::Tree);
  EXPECT_NEAR(dets[0].score, 0.9f, 1e-6);
  EXPECT_TRUE(boxNear(dets[0].box, 24, 20, 40, 28, 1e-4));
  // A 128 x 64 frame is scaled by 0.5 and padded 16 rows on top: input (24, 20)-(40, 28) is frame
  // (48, 8)-(80, 24).
  dets = d.detect(cv::Mat(64, 128, CV_8UC3, cv::Scalar::all(50)));
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_TRUE(boxNear(dets[0].box, 48, 8, 80, 24, 1e-3));
  // Boxes are clipped to the frame: a 32 x 8 frame (scale 2, 24 rows of padding on top) puts the
  // box at y in [-2, 2], x in [12, 20].
  dets = d.detect(cv::Mat(8, 32, CV_8UC3, cv::Scalar::all(50)));
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_FLOAT_EQ(dets[0].box.y1, 0.f);
  EXPECT_NEAR(dets[0].box.y2, 2.f, 1e-3);
  EXPECT_NEAR(dets[0].box.x1, 12.f, 1e-3);
  EXPECT_NEAR(dets[0].box.x2, 20.f, 1e-3);
}

TEST(DecodedFixture, ClassMapDiscardsAndKeepDiscarded) {
  ClassMap only_poles;
  only_poles.set("pole", ObstacleClass::Pole);
  DetectorConfig cfg;
  cfg.conf_threshold = 0.1f;  // the pole score 0.2 passes
  Detector d(fixture("decoded_simple.onnx"), only_poles, cfg);
  auto dets = d.detect(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(0)));
  ASSERT_EQ(dets.size(), 1u);  // trees discarded before the decode
  EXPECT_EQ(dets[0].class_name, "pole");
  EXPECT_NEAR(dets[0].score, 0.2f, 1e-6);
  cfg.keep_discarded = true;
  Detector all(fixture("decoded_simple.onnx"), only_poles, cfg);
  dets = all.detect(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(0)));
  ASSERT_EQ(dets.size(), 1u);  // one box per anchor (best class): the tree, kept but discarded
  EXPECT_EQ(dets[0].class_name, "tree");
  EXPECT_TRUE(dets[0].discarded());
}

TEST(Detector, RejectsBadImagesAndAcceptsGray) {
  Detector d(fixture("stock_tiny_op12.onnx"));
  EXPECT_THROW(d.detect(cv::Mat()), gapf::InputError);
  EXPECT_THROW(d.detect(cv::Mat(10, 10, CV_32FC3)), gapf::InputError);
  EXPECT_NO_THROW(d.detect(cv::Mat(30, 40, CV_8UC1, cv::Scalar(7))));
}

TEST(Detector, ConcurrentCallsGiveTheSerialResults) {
  Detector d(fixture("stock_tiny_op17.onnx"));
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 4; ++k) frames.push_back(testFrameBgr(64 + 16 * k, 96 + 8 * k));
  std::vector<std::vector<Detection>> serial;
  for (const auto& f : frames) serial.push_back(d.detect(f));
  std::vector<std::vector<Detection>> parallel(frames.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    threads.emplace_back([&, k] {
      for (int rep = 0; rep < 5; ++rep) parallel[k] = d.detect(frames[k]);
    });
  }
  for (auto& t : threads) t.join();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_EQ(parallel[k].size(), serial[k].size());
    for (std::size_t i = 0; i < serial[k].size(); ++i) {
      EXPECT_EQ(parallel[k][i].box.x1, serial[k][i].box.x1);
      EXPECT_EQ(parallel[k][i].score, serial[k][i].score);
    }
  }
}

TEST(InputSizeOverride, CutModelRunsAtAnotherSize) {
  DetectorConfig cfg;
  cfg.input_size = {128, 96};
  Detector d(fixture("stock_tiny_op12.onnx"), {}, cfg);
  EXPECT_EQ(d.info().input_size, cv::Size(128, 96));
  EXPECT_EQ(d.info().exported_size, cv::Size(64, 64));
  EXPECT_EQ(d.info().num_anchors, 16 * 12 + 8 * 6 + 4 * 3);
  const cv::Mat raw = d.forwardRaw(testFrameBgr(96, 128));
  EXPECT_EQ(raw.size[2], 252);
  EXPECT_NO_THROW(d.detect(testFrameBgr(100, 200)));
}
