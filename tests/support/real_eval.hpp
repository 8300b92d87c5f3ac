#pragma once
// The real-frame metric of models/evaluate_real.py (definitions: models/REAL-EVAL.md), in C++ for
// the CI test: per class labelled / found / detections at IoU 0.3 and 0.5, the clump rule (a label
// IoU matching left unmatched counts as found when its fragments -- same-class detections with at
// least half of their area inside it -- cover at least half of its pixels) and the pixel share of
// labelled tree and building area that same-class boxes cover. Header-only; needs OpenCV core.
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gapf::testing::real_eval {

inline constexpr int kClasses = 4;              // 0 tree, 1 pole, 2 sign, 3 building (models/names.txt)
inline constexpr double kClumpIou = 0.3;        // the IoU threshold the clump rule is added to
inline constexpr double kClumpCover = 0.5;      // share of a label its fragments must cover
inline constexpr double kFragmentInside = 0.5;  // share of a detection inside a label to be its fragment

struct Box {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  double area() const { return std::max(0.0, x2 - x1) * std::max(0.0, y2 - y1); }
};

struct Labelled {
  int cls = 0;
  Box box;
};

struct Scored {
  Box box;
  double score = 0;
};

inline double interArea(const Box& a, const Box& b) {
  const double iw = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const double ih = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  return iw > 0 && ih > 0 ? iw * ih : 0.0;
}

inline double iou(const Box& a, const Box& b) {
  const double inter = interArea(a, b);
  if (inter <= 0) return 0.0;
  const double u = a.area() + b.area() - inter;
  return u > 0 ? inter / u : 0.0;
}

// YOLO txt (`cls cx cy w h` normalised; blank and `#` lines skipped), boxes in pixels clipped to
// the frame. Throws std::runtime_error naming file and line.
inline std::vector<Labelled> readYoloLabels(const std::string& path, int width, int height) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<Labelled> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream ss(line);
    std::vector<std::string> parts;
    for (std::string p; ss >> p;) parts.push_back(p);
    if (parts.empty() || parts[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (parts.size() != 5) throw std::runtime_error(where + "expected `cls cx cy w h`");
    Labelled l;
    double cx, cy, w, h;
    try {
      l.cls = std::stoi(parts[0]);
      cx = std::stod(parts[1]), cy = std::stod(parts[2]), w = std::stod(parts[3]), h = std::stod(parts[4]);
    } catch (const std::exception&) {
      throw std::runtime_error(where + "not numbers");
    }
    if (l.cls < 0 || l.cls >= kClasses) throw std::runtime_error(where + "class out of range");
    if (!(w > 0 && h > 0) || !std::isfinite(cx) || !std::isfinite(cy)) throw std::runtime_error(where + "bad box");
    auto clip = [](double v, double hi) { return std::min(std::max(v, 0.0), hi); };
    l.box = {clip((cx - w / 2) * width, width), clip((cy - h / 2) * height, height),
             clip((cx + w / 2) * width, width), clip((cy + h / 2) * height, height)};
    out.push_back(l);
  }
  return out;
}

// Pixels [p0, p1) whose centres lie in [lo, hi): floor(lo + 0.5) .. floor(hi + 0.5).
inline std::pair<int, int> pixelSpan(double lo, double hi, int n) {
  auto c = [n](double v) { return std::max(0, std::min(n, static_cast<int>(std::floor(v + 0.5)))); };
  return {c(lo), c(hi)};
}

inline void fill(cv::Mat1b& mask, const Box& b) {
  const auto [x0, x1] = pixelSpan(b.x1, b.x2, mask.cols);
  const auto [y0, y1] = pixelSpan(b.y1, b.y2, mask.rows);
  if (x1 > x0 && y1 > y0) mask(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(1);
}

// Detections in descending score order (ties: earlier first) each take the unmatched label of
// highest IoU >= thr (ties: the earlier label). Returns label -> detection index or -1.
inline std::vector<int> greedyMatch(const std::vector<Box>& labels, const std::vector<Scored>& dets, double thr,
                                    std::vector<int>* label_of_det = nullptr) {
  std::vector<int> det_of(labels.size(), -1), lab_of(dets.size(), -1);
  std::vector<size_t> order(dets.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return dets[a].score > dets[b].score; });
  for (size_t j : order) {
    int best = -1;
    double best_iou = thr;
    for (size_t i = 0; i < labels.size(); ++i) {
      if (det_of[i] >= 0) continue;
      const double o = iou(dets[j].box, labels[i]);
      if (o >= best_iou && (best < 0 || o > best_iou)) best = static_cast<int>(i), best_iou = o;
    }
    if (best >= 0) det_of[static_cast<size_t>(best)] = static_cast<int>(j), lab_of[j] = best;
  }
  if (label_of_det) *label_of_det = lab_of;
  return det_of;
}

inline bool isFragmentOf(const Box& det, const Box& label) {
  const double a = det.area();
  return a > 0 && interArea(det, label) >= kFragmentInside * a;
}

// Share of the label's pixels covered by the union of its fragments.
inline double clumpCover(const Box& label, const std::vector<Scored>& dets, int width, int height) {
  const auto [x0, x1] = pixelSpan(label.x1, label.x2, width);
  const auto [y0, y1] = pixelSpan(label.y1, label.y2, height);
  if (x1 <= x0 || y1 <= y0) return 0.0;
  cv::Mat1b m(y1 - y0, x1 - x0, uchar{0});
  for (const auto& d : dets) {
    if (!isFragmentOf(d.box, label)) continue;
    fill(m, {d.box.x1 - x0, d.box.y1 - y0, d.box.x2 - x0, d.box.y2 - y0});
  }
  return static_cast<double>(cv::countNonZero(m)) / static_cast<double>(m.total());
}

struct ClassCounts {
  long labelled = 0, detections = 0;
  long found_iou03 = 0, correct_iou03 = 0, found_iou05 = 0, correct_iou05 = 0;
  long found_clump = 0, correct_clump = 0;
  long label_area_px = 0, covered_area_px = 0;  // tree and building only

  ClassCounts& operator+=(const ClassCounts& o) {
    labelled += o.labelled, detections += o.detections;
    found_iou03 += o.found_iou03, correct_iou03 += o.correct_iou03;
    found_iou05 += o.found_iou05, correct_iou05 += o.correct_iou05;
    found_clump += o.found_clump, correct_clump += o.correct_clump;
    label_area_px += o.label_area_px, covered_area_px += o.covered_area_px;
    return *this;
  }
  static double ratio(long a, long b) { return b > 0 ? double(a) / double(b) : -1.0; }  // -1: undefined
  double recallClump() const { return ratio(found_clump, labelled); }
  double precisionClump() const { return ratio(correct_clump, detections); }
  double areaCover() const { return ratio(covered_area_px, label_area_px); }
};

inline bool hasArea(int cls) { return cls == 0 || cls == 3; }  // tree, building

// One class of one image.
inline ClassCounts evaluateClass(int cls, const std::vector<Box>& labels, const std::vector<Scored>& dets, int width,
                                 int height) {
  ClassCounts r;
  r.labelled = static_cast<long>(labels.size());
  r.detections = static_cast<long>(dets.size());
  for (double t : {0.3, 0.5}) {
    std::vector<int> lab_of;
    const std::vector<int> det_of = greedyMatch(labels, dets, t, &lab_of);
    const long found = std::count_if(det_of.begin(), det_of.end(), [](int j) { return j >= 0; });
    const long correct = std::count_if(lab_of.begin(), lab_of.end(), [](int i) { return i >= 0; });
    if (t == 0.5) {
      r.found_iou05 = found, r.correct_iou05 = correct;
      continue;
    }
    r.found_iou03 = found, r.correct_iou03 = correct;
    r.found_clump = found;
    for (size_t i = 0; i < labels.size(); ++i) {
      if (det_of[i] < 0 && clumpCover(labels[i], dets, width, height) >= kClumpCover) ++r.found_clump;
    }
    for (size_t j = 0; j < dets.size(); ++j) {
      const bool fragment = std::any_of(labels.begin(), labels.end(), [&](const Box& l) { return isFragmentOf(dets[j].box, l); });
      if (lab_of[j] >= 0 || fragment) ++r.correct_clump;
    }
  }
  if (hasArea(cls)) {
    cv::Mat1b lm(height, width, uchar{0}), dm(height, width, uchar{0});
    for (const auto& b : labels) fill(lm, b);
    for (const auto& d : dets) fill(dm, d.box);
    r.label_area_px = cv::countNonZero(lm);
    cv::Mat1b both;
    cv::bitwise_and(lm, dm, both);
    r.covered_area_px = cv::countNonZero(both);
  }
  return r;
}

}  // namespace gapf::testing::real_eval
