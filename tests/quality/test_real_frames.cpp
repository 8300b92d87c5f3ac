// The bundled models on the 4 labelled real DJI photos of tests/data/real-dev/dji-photos, run as
// `gapf detect` runs them (default DetectorConfig: conf 0.25, NMS IoU 0.45; classes by name), scored
// with the metric of models/evaluate_real.py (tests/support/real_eval.hpp; definitions in
// models/REAL-EVAL.md): a regression guard, not a target. Two setups: the default model on whole
// frames, and the real-frame model (models/gapf-real-csp.onnx) with `--tiles auto`, the way
// detect/README.md tells a user to run real photos.
//
// Re-measure (after changing a model): build quality_test_real_frames and run it; it prints one
// "[ figures  ]" line per setup and class. Or run the Python tool, which gives the same counts:
//   /usr/bin/python3 models/evaluate_real.py tests/data/real-dev/dji-photos [--model M --tiles auto]
// then set the floors below just under the measured figures. GAPF_TEST_MODEL=M.onnx runs a
// candidate model instead of models/gapf-yolov8n.onnx in the default setup.
#include "gapf/common/obstacle_class.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/tiling_config.hpp"
#include "real_eval.hpp"
#include "test_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <ostream>

using namespace gapf;
namespace re = gapf::testing::real_eval;

namespace {

// ---- Floors (the one table to change when a model changes) ---------------------------------
// Recall at IoU 0.3 with the clump rule, per class, and the pooled share of labelled tree +
// building area covered by same-class boxes, on two sets: the two report photos, which no model
// was trained on (DJI_0010 nadir, DJI_0022 pitch -77; models/REAL-EVAL.md "Held out"), and all
// four (models/photo_crops.py trains on DJI_0012 and DJI_0019 only, so a model trained with them
// is partly remembering there).
struct Floors {
  std::array<double, 4> recall;  // tree, pole, sign, building
  double tree_building_area_cover;
};
struct Setup {
  const char* name;
  std::filesystem::path model;
  const char* tiles;  // as --tiles takes it
  Floors held_out, all_four;
};
// Measured (models/REPORT.md): the default model (stage 5) on whole frames: report photos tree 4
// of 15, building 1 of 12, no pole or sign, area 0.4035; all four tree 5 of 46, building 4 of 47,
// area 0.3389. The real-frame model (stage 6) with tiles: report photos tree 13 of 15, pole 9 of
// 26, sign 3 of 24, building 5 of 12, area 0.4084; all four tree 26 of 46, pole 29 of 78, sign 7
// of 48, building 22 of 47, area 0.4476.
const Setup kSetups[] = {
    {"default", gapf::testing::testModelPath(), "off", {{0.26, 0.0, 0.0, 0.08}, 0.40}, {{0.10, 0.0, 0.0, 0.08}, 0.33}},
    {"real-csp", std::filesystem::path(GAPF_SOURCE_DIR) / "models/gapf-real-csp.onnx", "auto", {{0.86, 0.34, 0.12, 0.41}, 0.40}, {{0.56, 0.37, 0.14, 0.46}, 0.44}},
};
// ---------------------------------------------------------------------------------------------

// gtest names a parameter in its output with this, not with the struct's bytes.
void PrintTo(const Setup& setup, std::ostream* os) { *os << setup.name << " (--tiles " << setup.tiles << ")"; }

const char* const kPhotos[] = {"DJI_0010", "DJI_0012", "DJI_0019", "DJI_0022"};
bool heldOut(const std::string& stem) { return stem == "DJI_0010" || stem == "DJI_0022"; }

struct Totals {
  std::array<re::ClassCounts, re::kClasses> per_class;
  double tree_building_area_cover = -1;
};

void finish(Totals& t, const char* set) {
  const auto& tree = t.per_class[0];
  const auto& bld = t.per_class[3];
  t.tree_building_area_cover = re::ClassCounts::ratio(tree.covered_area_px + bld.covered_area_px,
                                                      tree.label_area_px + bld.label_area_px);
  for (ObstacleClass c : kAllObstacleClasses) {
    const auto& r = t.per_class[static_cast<size_t>(c)];
    std::printf("[ figures  ] %-18s %-8s labelled %3ld detections %3ld | IoU0.3 %3ld | IoU0.5 %3ld | 0.3+clump %3ld"
                " recall %.3f precision %.3f | area %ld of %ld px\n",
                set, std::string(toString(c)).c_str(), r.labelled, r.detections, r.found_iou03, r.found_iou05, r.found_clump,
                r.recallClump(), r.precisionClump(), r.covered_area_px, r.label_area_px);
  }
  std::printf("[ figures  ] %-18s tree+building area cover %.4f\n", set, t.tree_building_area_cover);
}

struct Sets {
  Totals held_out, all_four;
};

const Sets& realFrameTotals(const Setup& setup) {
  static std::map<std::string, Sets> cache;
  if (const auto it = cache.find(setup.name); it != cache.end()) return it->second;
  Sets out;
  detect::DetectorConfig cfg;
  cfg.tiling = detect::parseTiling(setup.tiles);
  const detect::Detector detector(setup.model, detect::ClassMap{}, cfg);
  const std::filesystem::path dir = std::filesystem::path(GAPF_TEST_DATA_DIR) / "real-dev/dji-photos";
  for (const char* stem : kPhotos) {
    const cv::Mat bgr = cv::imread((dir / (std::string(stem) + ".JPG")).string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error(std::string("cannot read ") + stem);
    const auto labels = re::readYoloLabels((dir / "labels" / (std::string(stem) + ".txt")).string(), bgr.cols, bgr.rows);
    std::array<std::vector<re::Box>, re::kClasses> lab;
    std::array<std::vector<re::Scored>, re::kClasses> det;
    for (const auto& l : labels) lab[static_cast<size_t>(l.cls)].push_back(l.box);
    for (const auto& d : detector.detect(bgr)) {
      if (d.discarded()) continue;
      det[static_cast<size_t>(*d.obstacle_class)].push_back({{d.box.x1, d.box.y1, d.box.x2, d.box.y2}, d.score});
    }
    for (int c = 0; c < re::kClasses; ++c) {
      const auto k = static_cast<size_t>(c);
      const re::ClassCounts counts = re::evaluateClass(c, lab[k], det[k], bgr.cols, bgr.rows);
      out.all_four.per_class[k] += counts;
      if (heldOut(stem)) out.held_out.per_class[k] += counts;
    }
  }
  finish(out.held_out, (std::string(setup.name) + " held-out").c_str());
  finish(out.all_four, (std::string(setup.name) + " all four").c_str());
  return cache.emplace(setup.name, out).first->second;
}

void expectAboveFloors(const Totals& t, const Floors& f, const char* set) {
  for (ObstacleClass c : kAllObstacleClasses) {
    const auto& r = t.per_class[static_cast<size_t>(c)];
    ASSERT_GT(r.labelled, 0) << set << " " << toString(c);
    EXPECT_GE(r.recallClump(), f.recall[static_cast<size_t>(c)]) << set << " " << toString(c) << ": " << r.found_clump << " of " << r.labelled;
  }
  EXPECT_GE(t.tree_building_area_cover, f.tree_building_area_cover) << set;
}

}  // namespace

class RealFrames : public ::testing::TestWithParam<Setup> {};

TEST_P(RealFrames, LabelsCoverEveryClass) {
  const Sets& s = realFrameTotals(GetParam());
  for (ObstacleClass c : kAllObstacleClasses) {
    EXPECT_GT(s.held_out.per_class[static_cast<size_t>(c)].labelled, 0) << toString(c);
    EXPECT_GT(s.all_four.per_class[static_cast<size_t>(c)].labelled, 0) << toString(c);
  }
}

TEST_P(RealFrames, HeldOutPhotosStayAboveTheFloors) {
  expectAboveFloors(realFrameTotals(GetParam()).held_out, GetParam().held_out, "held-out");
}

TEST_P(RealFrames, AllFourPhotosStayAboveTheFloors) {
  expectAboveFloors(realFrameTotals(GetParam()).all_four, GetParam().all_four, "all four");
}

INSTANTIATE_TEST_SUITE_P(Models, RealFrames, ::testing::ValuesIn(kSetups),
                         [](const ::testing::TestParamInfo<Setup>& param_info) {
                           std::string n = param_info.param.name;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The metric itself, on hand-made boxes (the same cases hold for models/evaluate_real.py).
TEST(RealEvalMetric, GreedyMatchingIsOneToOneByScore) {
  const std::vector<re::Box> labels{{0, 0, 100, 100}};
  const std::vector<re::Scored> dets{{{5, 5, 105, 105}, 0.4}, {{0, 0, 100, 100}, 0.9}};
  std::vector<int> lab_of;
  const auto det_of = re::greedyMatch(labels, dets, 0.5, &lab_of);
  EXPECT_EQ(det_of[0], 1);  // the higher score takes the label
  EXPECT_EQ(lab_of[0], -1);
  const auto r = re::evaluateClass(0, labels, dets, 200, 200);
  EXPECT_EQ(r.found_iou05, 1);
  EXPECT_EQ(r.correct_iou05, 1);
  EXPECT_EQ(r.correct_clump, 2);  // the second box is a fragment (90% of it inside the label)
}

TEST(RealEvalMetric, FragmentsCoveringHalfAClumpFindIt) {
  const std::vector<re::Box> clump{{0, 0, 100, 100}};
  // Four 40x40 boxes inside: 64% of the clump, each IoU 0.16.
  std::vector<re::Scored> frags{{{0, 0, 40, 40}, 0.5}, {{50, 0, 90, 40}, 0.5}, {{0, 50, 40, 90}, 0.5}, {{50, 50, 90, 90}, 0.5}};
  auto r = re::evaluateClass(0, clump, frags, 200, 200);
  EXPECT_EQ(r.found_iou03, 0);
  EXPECT_EQ(r.found_clump, 1);
  EXPECT_EQ(r.correct_clump, 4);
  frags.resize(2);  // 32%: not found
  EXPECT_EQ(re::evaluateClass(0, clump, frags, 200, 200).found_clump, 0);
  // One box 4x the label's size covers it all but is nobody's fragment.
  const std::vector<re::Scored> huge{{{0, 0, 200, 200}, 0.9}};
  r = re::evaluateClass(0, clump, huge, 200, 200);
  EXPECT_EQ(r.found_clump, 0);
  EXPECT_EQ(r.correct_clump, 0);
  EXPECT_EQ(r.label_area_px, 10000);
  EXPECT_EQ(r.covered_area_px, 10000);
}

TEST(RealEvalMetric, AreaCoverCountsTheUnionOfBoxesOnce) {
  const std::vector<re::Box> labels{{0, 0, 10, 10}, {5, 0, 15, 10}};  // union 150 px
  const std::vector<re::Scored> dets{{{0, 0, 10, 5}, 0.5}, {{0, 0, 10, 5}, 0.4}};  // 50 px, twice
  const auto r = re::evaluateClass(3, labels, dets, 20, 20);
  EXPECT_EQ(r.label_area_px, 150);
  EXPECT_EQ(r.covered_area_px, 50);
  EXPECT_EQ(re::evaluateClass(1, labels, dets, 20, 20).label_area_px, 0);  // poles: no area figure
}
