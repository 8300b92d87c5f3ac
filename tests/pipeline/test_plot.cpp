// `gapf plot` pictures: top and side PNGs with every layer the issue asks for, by colour.
#include "gapf/common/input_error.hpp"
#include "export_test_util.hpp"

#include "gapf/common/atomic_file.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace gapf::pipeline {
namespace {

// Pixels within `tol` of a BGR colour, left of the legend (whose swatches have every colour; it
// is the 240 rightmost pixel columns).
int countColour(const cv::Mat& bgr, cv::Vec3b c, int tol = 12) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols - 240; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol) ++n;
    }
  return n;
}

// The plot's colours (pipeline/src/plot.cpp, BGR).
const cv::Vec3b kPath{0, 0, 235}, kGlobal{255, 80, 30}, kRaw{150, 150, 0}, kSubGoal{208, 0, 208}, kTree{168, 160, 154};
const cv::Vec3b kBuilding{0x6b, 0x7d, 0x8b}, kTreeClass{0x57, 0x8b, 0x2e}, kPole{0xb4, 0x82, 0x46}, kSign{0x00, 0x8c, 0xff};

TEST(Plot, DrawsEveryLayer) {
  const auto dir = test::scratchDir();
  const PlotFiles files = plotPath(test::complexRaw(), dir);
  EXPECT_EQ(files.top, dir / "paper-complex-top.png");
  EXPECT_EQ(files.side, dir / "paper-complex-side.png");
  for (const auto& f : {files.top, files.side}) {
    SCOPED_TRACE(f.string());
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty());
    EXPECT_GT(img.cols, 1000);
    EXPECT_GT(img.rows, 500);
    EXPECT_GT(countColour(img, kPath, 4), 300) << "final path";
    EXPECT_GT(countColour(img, kSubGoal, 4), 100) << "sub-goal escape";
    EXPECT_GT(countColour(img, kGlobal, 4), 200) << "global (IRRT) path from the tree";
    EXPECT_GT(countColour(img, kTree, 4), 100) << "RRT tree";
    for (const cv::Vec3b& c : {kBuilding, kTreeClass, kPole, kSign}) EXPECT_GT(countColour(img, c, 20), 200) << "class colour";
  }
}

TEST(Plot, LayersCanBeLeftOutAndTheRawPathAdded) {
  const auto dir = test::scratchDir();
  PlotConfig cfg;
  cfg.draw_tree = false;
  PathDocument doc = test::complexFinal();
  plotPath(doc, dir / "plain", cfg);
  attachRawPath(doc, test::complexRaw());
  plotPath(doc, dir / "raw", cfg);
  const cv::Mat plain = cv::imread((dir / "plain" / "paper-complex-top.png").string());
  const cv::Mat raw = cv::imread((dir / "raw" / "paper-complex-top.png").string());
  ASSERT_FALSE(plain.empty());
  ASSERT_FALSE(raw.empty());
  EXPECT_LT(countColour(plain, kTree, 4), 50) << "tree drawn although switched off";
  EXPECT_LT(countColour(plain, kSubGoal, 4), 10) << "post-processed waypoints have no sub-goal stage";
  EXPECT_GT(countColour(raw, kSubGoal, 4), 100);
  EXPECT_GT(countColour(raw, kRaw, 4), 100);
}

TEST(Plot, SameDocumentSameBytes) {
  const auto dir = test::scratchDir();
  const PathDocument doc = test::complexRaw();
  plotPath(doc, dir / "a", {}, "x");
  plotPath(doc, dir / "b", {}, "x");
  EXPECT_EQ(readFile(dir / "a" / "x-top.png"), readFile(dir / "b" / "x-top.png"));
  EXPECT_EQ(readFile(dir / "a" / "x-side.png"), readFile(dir / "b" / "x-side.png"));
}

TEST(Plot, RejectsABadSize) {
  PlotConfig cfg;
  cfg.size_px = 10;
  EXPECT_THROW(plotPath(test::complexRaw(), test::scratchDir(), cfg), gapf::InputError);
}

}  // namespace
}  // namespace gapf::pipeline
