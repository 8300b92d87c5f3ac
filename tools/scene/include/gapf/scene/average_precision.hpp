#pragma once
// Average precision of detections against ground-truth boxes: one definition for the bundled
// model's quality test (tests/quality/test_detector_map.cpp) and gapf-eval-detect, so that the test
// checks what the tool measures.
#include <opencv2/core/types.hpp>

#include <algorithm>
#include <vector>

namespace gapf::scene {

struct Scored {
  float score;
  int frame;
  cv::Rect2d box;
};

inline double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// Average precision at IoU 0.5 for one class: greedy matching by descending score, COCO-style
// 101-point interpolation. -1 when there is no ground truth.
inline double averagePrecision(std::vector<Scored> dets, const std::vector<std::vector<cv::Rect2d>>& truth) {
  size_t n_truth = 0;
  for (const auto& t : truth) n_truth += t.size();
  if (n_truth == 0) return -1.0;
  std::sort(dets.begin(), dets.end(), [](const Scored& a, const Scored& b) { return a.score > b.score; });
  std::vector<std::vector<bool>> taken(truth.size());
  for (size_t f = 0; f < truth.size(); ++f) taken[f].assign(truth[f].size(), false);
  std::vector<double> precision, recall;
  size_t tp = 0, fp = 0;
  for (const auto& d : dets) {
    int best = -1;
    double best_iou = 0.5;
    const auto& t = truth[static_cast<size_t>(d.frame)];
    for (size_t k = 0; k < t.size(); ++k) {
      const double o = iou(d.box, t[k]);
      if (!taken[static_cast<size_t>(d.frame)][k] && o >= best_iou) {
        best = static_cast<int>(k);
        best_iou = o;
      }
    }
    if (best >= 0) {
      taken[static_cast<size_t>(d.frame)][static_cast<size_t>(best)] = true;
      ++tp;
    } else {
      ++fp;
    }
    precision.push_back(double(tp) / double(tp + fp));
    recall.push_back(double(tp) / double(n_truth));
  }
  // Precision envelope, sampled at recall 0, 0.01, ..., 1.
  for (size_t i = precision.size(); i-- > 1;) precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double ap = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double r = k / 100.0;
    const auto it = std::lower_bound(recall.begin(), recall.end(), r);
    ap += it == recall.end() ? 0.0 : precision[static_cast<size_t>(it - recall.begin())];
  }
  return ap / 101.0;
}

}  // namespace gapf::scene
