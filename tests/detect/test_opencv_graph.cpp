// The Detector's speed settings compute what the graph as exported computes: the SiLU rewrite (one
// fused activation instead of Mul(x, Sigmoid(x))) and the rectangular input.
#include "gapf/detect/detector.hpp"
#include "gapf/detect/onnx_model.hpp"
#include "detect_test_util.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

using namespace gapf::detect;
using gapf::detect::testing::fixture;
using gapf::detect::testing::testFrameBgr;

namespace {

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.total(), b.total());
  return cv::norm(a.reshape(1, 1), b.reshape(1, 1), cv::NORM_INF);
}

}  // namespace

TEST(SiluRewrite, ReplacesEveryMulOfSigmoidAndKeepsTheCut) {
  GraphRewrites rw;
  rw.fuse_silu = true;
  const PreparedModel fused = prepareOnnxModel(fixture("stock_tiny_op12.onnx"), {}, rw);
  const PreparedModel plain = prepareOnnxModel(fixture("stock_tiny_op12.onnx"));
  EXPECT_EQ(plain.silu_fused, 0);
  // Every SiLU of the backbone, neck and head before the cut (the fixture has no other Sigmoid
  // before it: its Sigmoid on the class scores is in the decode tail, which is cut off).
  EXPECT_GT(fused.silu_fused, 5);
  EXPECT_TRUE(fused.cut);
  EXPECT_LT(fused.bytes.size(), plain.bytes.size());
}

TEST(SiluRewrite, SameRawOutputAsTheGraphAsExported) {
  for (const char* name : {"stock_tiny_op12.onnx", "stock_tiny_op17.onnx", "raw_head.onnx"}) {
    DetectorConfig on, off;
    off.fuse_silu = false;
    const Detector a(fixture(name), {}, on), b(fixture(name), {}, off);
    const cv::Size in = a.info().input_size;
    const cv::Mat frame = testFrameBgr(in.height, in.width);
    const cv::Mat ra = a.forwardRaw(frame), rb = b.forwardRaw(frame);
    const double scale = std::max(1.0, cv::norm(rb.reshape(1, 1), cv::NORM_INF));
    EXPECT_LT(maxAbsDiff(ra, rb), 1e-4 * scale) << name;
    // Not the same bits on every anchor would be fine; a different function would not.
    EXPECT_GT(cv::norm(rb.reshape(1, 1), cv::NORM_INF), 0.0) << name;
  }
}

TEST(RectInput, PadsOnlyToTheStrideAndMapsBoxesToTheFrame) {
  DetectorConfig rect;
  rect.rect_input = true;
  rect.conf_threshold = 0.f;
  const Detector d(fixture("stock_tiny_op12.onnx"), {}, rect);  // 64x64 input
  // A 2:1 frame: 64x32 after the letterbox, 32 is a multiple of 32: no padding at all.
  const cv::Mat wide = testFrameBgr(50, 100);
  Letterbox lb;
  const cv::Mat raw = d.forwardRaw(wide, &lb);
  EXPECT_EQ(lb.input_size, cv::Size(64, 32));
  EXPECT_EQ(lb.pad_y, 0);
  ASSERT_EQ(raw.dims, 3);
  EXPECT_EQ(raw.size[2], anchorCount({64, 32}, {8, 16, 32}));
  const auto dets = d.detect(wide);
  ASSERT_FALSE(dets.empty());
  for (const auto& det : dets) {
    EXPECT_GE(det.box.x1, 0.f);
    EXPECT_LE(det.box.x2, 100.f);
    EXPECT_LE(det.box.y2, 50.f);
  }
  // A square frame: the rectangular input is the square input, the output identical.
  DetectorConfig square = rect;
  square.rect_input = false;
  const Detector s(fixture("stock_tiny_op12.onnx"), {}, square);
  const cv::Mat sq = testFrameBgr(64, 64);
  EXPECT_EQ(maxAbsDiff(d.forwardRaw(sq), s.forwardRaw(sq)), 0.0);
}
