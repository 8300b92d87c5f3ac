// Tiled inference: the tile grid and the merge of per-tile detections (seams, duplicates, pieces).
#include "gapf/common/input_error.hpp"
#include "gapf/detect/tiling.hpp"
#include "detect_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace gapf::detect;
using gapf::detect::testing::boxNear;

namespace {

Detection det(float x1, float y1, float x2, float y2, float score, int cls = 0) {
  Detection d;
  d.box = {x1, y1, x2, y2};
  d.score = score;
  d.class_id = cls;
  d.class_name = cls == 0 ? "tree" : "pole";
  return d;
}

// Boxes clipped to a tile, as the detector returns them for that tile (frame pixels).
Detection clipTo(Detection d, const cv::Rect& t) {
  d.box.x1 = std::clamp<float>(d.box.x1, t.x, t.x + t.width);
  d.box.x2 = std::clamp<float>(d.box.x2, t.x, t.x + t.width);
  d.box.y1 = std::clamp<float>(d.box.y1, t.y, t.y + t.height);
  d.box.y2 = std::clamp<float>(d.box.y2, t.y, t.y + t.height);
  return d;
}

const cv::Size kFrame(2000, 1000);
// Two tiles side by side, 200 px of overlap: A = [0, 1100), B = [900, 2000).
const std::vector<cv::Rect> kTiles{{0, 0, 1100, 1000}, {900, 0, 1100, 1000}};

std::vector<Detection> merge(const std::vector<std::vector<Detection>>& per_tile,
                             const std::vector<Detection>& whole = {}) {
  return mergeTileDetections(per_tile, kTiles, kFrame, whole, TilingConfig{}, 0.45f, 300);
}

}  // namespace

TEST(Tiling, ParsesTheOption) {
  EXPECT_EQ(parseTiling("off").mode, TilingConfig::Mode::Off);
  EXPECT_EQ(parseTiling("auto").mode, TilingConfig::Mode::Auto);
  const TilingConfig g = parseTiling("3x2");
  EXPECT_EQ(g.mode, TilingConfig::Mode::Grid);
  EXPECT_EQ(g.cols, 3);
  EXPECT_EQ(g.rows, 2);
  EXPECT_EQ(toString(g), "3x2");
  for (const char* bad : {"", "3", "3x", "0x2", "3x2x1", "17x1", "axb", "3x2 "}) {
    EXPECT_THROW(parseTiling(bad), gapf::InputError) << bad;
  }
}

TEST(Tiling, AutoTilesOnlyFramesTooLargeForTheInput) {
  TilingConfig cfg;
  cfg.mode = TilingConfig::Mode::Auto;
  const cv::Size in(640, 640);
  EXPECT_TRUE(tileGrid({640, 640}, in, cfg).empty());
  EXPECT_TRUE(tileGrid({1920, 1080}, in, cfg).empty());  // scale 1/3: at or above the rule's 0.3
  for (const cv::Size frame : {cv::Size(2704, 1520), cv::Size(3840, 2160), cv::Size(4000, 2250)}) {
    const auto tiles = tileGrid(frame, in, cfg);
    ASSERT_GT(tiles.size(), 1u) << frame;
    cv::Mat covered(frame, CV_8U, cv::Scalar(0));
    for (const auto& t : tiles) {
      ASSERT_EQ(t, t & cv::Rect({0, 0}, frame)) << "tile inside the frame";
      // Each tile is letterboxed at >= tile_scale (0.5): at most 1280 px a side for a 640 input.
      EXPECT_LE(std::max(t.width, t.height), 1280);
      covered(t).setTo(1);
    }
    EXPECT_EQ(cv::countNonZero(covered), frame.area()) << "tiles cover " << frame;
  }
  // 4K: 4 x 2 tiles of 1280 px; neighbours share at least 15% of a side.
  const auto t4k = tileGrid({3840, 2160}, in, cfg);
  ASSERT_EQ(t4k.size(), 8u);
  EXPECT_GE(t4k[0].x + t4k[0].width - t4k[1].x, 0.15 * 1280);
  EXPECT_GE(t4k[0].y + t4k[0].height - t4k[4].y, 0.15 * 1280);
}

TEST(Tiling, GridHasTheAskedTilesAndOverlap) {
  const auto tiles = tileGrid({3000, 2000}, {640, 640}, parseTiling("3x2"));
  ASSERT_EQ(tiles.size(), 6u);
  EXPECT_EQ(tiles.front().tl(), cv::Point(0, 0));
  EXPECT_EQ(tiles.back().br(), cv::Point(3000, 2000));
  EXPECT_GE(tiles[0].br().x - tiles[1].x, static_cast<int>(0.15 * tiles[0].width) - 1);
  EXPECT_TRUE(tileGrid({3000, 2000}, {640, 640}, parseTiling("1x1")).empty());
  EXPECT_TRUE(tileGrid({3000, 2000}, {640, 640}, parseTiling("off")).empty());
}

TEST(Tiling, BoxCutByTheSeamBecomesOneUnion) {
  // A tree 700..1400 wide, larger than the 200 px overlap: each tile sees a piece ending at its seam.
  const Detection tree = det(700, 100, 1400, 400, 0.9f);
  const auto out = merge({{clipTo(det(700, 102, 1400, 398, 0.8f), kTiles[0])},
                          {clipTo(det(700, 98, 1400, 401, 0.7f), kTiles[1])}});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(boxNear(out[0].box, tree.box.x1, 98, tree.box.x2, 401, 0.01));
  EXPECT_FLOAT_EQ(out[0].score, 0.8f);  // the better piece's score
}

TEST(Tiling, ObjectInsideTheOverlapIsKeptOnce) {
  const auto out = merge({{det(950, 500, 1050, 600, 0.6f)}, {det(951, 501, 1049, 601, 0.7f)}});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 0.7f);
  EXPECT_TRUE(boxNear(out[0].box, 951, 501, 1049, 601, 0.01));
}

TEST(Tiling, DifferentClassesOrMisalignedPiecesAreNotJoined) {
  // A pole piece on one side of the seam and a tree piece on the other.
  auto out = merge({{det(1000, 100, 1100, 400, 0.8f, 1)}, {det(900, 100, 1200, 400, 0.7f, 0)}});
  EXPECT_EQ(out.size(), 2u);
  // Same class, both at the seam, but one above the other (overlap along the seam 0): two objects.
  out = merge({{det(1000, 100, 1100, 200, 0.8f)}, {det(900, 300, 1200, 400, 0.7f)}});
  EXPECT_EQ(out.size(), 2u);
  // Pieces that do not reach the seam are separate objects however close.
  out = merge({{det(1000, 100, 1080, 400, 0.8f)}, {det(1100, 100, 1200, 400, 0.7f)}});
  EXPECT_EQ(out.size(), 2u);
}

TEST(Tiling, PieceInsideTheWholeFrameBoxIsDropped) {
  // The whole frame saw the object entire; one tile only a piece of it (the other tile missed it).
  const auto out = merge({{clipTo(det(700, 100, 1400, 400, 0.5f), kTiles[0])}, {}}, {det(700, 100, 1400, 400, 0.6f)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(boxNear(out[0].box, 700, 100, 1400, 400, 0.01));
  // Even when the piece scored higher than the whole-frame box.
  const auto hi = merge({{clipTo(det(700, 100, 1400, 400, 0.9f), kTiles[0])}, {}}, {det(700, 100, 1400, 400, 0.6f)});
  ASSERT_EQ(hi.size(), 1u);
  EXPECT_TRUE(boxNear(hi[0].box, 700, 100, 1400, 400, 0.01));
  // A small object next to a large one of its class is not a piece of it.
  const auto two = merge({{det(100, 100, 130, 130, 0.5f)}, {}}, {det(120, 100, 600, 600, 0.6f)});
  EXPECT_EQ(two.size(), 2u);
}

TEST(Tiling, MergeIsIndependentOfInputOrder) {
  std::vector<std::vector<Detection>> per_tile{{}, {}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 40; ++i) {
      const float x = kTiles[k].x + u(rng) * 1000, y = u(rng) * 900, w = 10 + u(rng) * 200, h = 10 + u(rng) * 100;
      per_tile[k].push_back(clipTo(det(x, y, x + w, y + h, 0.3f + 0.6f * u(rng), i % 2), kTiles[k]));
    }
  }
  const auto a = merge(per_tile);
  for (auto& v : per_tile) std::shuffle(v.begin(), v.end(), rng);
  const auto b = merge(per_tile);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(boxNear(b[i].box, a[i].box.x1, a[i].box.y1, a[i].box.x2, a[i].box.y2, 0.0));
    EXPECT_EQ(a[i].score, b[i].score);
  }
  EXPECT_LT(a.size(), 80u);
}

TEST(Tiling, ObjectsLargeInATileComeFromTheWholeFrame) {
  // A building 800 px tall fills most of a 1000 px tile: the tile's boxes for it (the whole of it,
  // or a roof section) are dropped, the whole frame's box is the one kept.
  const auto out = merge({{det(100, 100, 500, 900, 0.9f, 0), det(120, 120, 300, 850, 0.8f, 0)}, {}},
                         {det(100, 100, 500, 900, 0.5f, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 0.5f);
  // Without the whole frame the tile's boxes are all there is, and stay.
  TilingConfig no_whole;
  no_whole.full_frame = false;
  const auto kept = mergeTileDetections({{det(100, 100, 500, 900, 0.9f, 0)}, {}}, kTiles, kFrame, {}, no_whole, 0.45f, 300);
  EXPECT_EQ(kept.size(), 1u);
}
