#include "gapf/detect/tiling.hpp"

#include "gapf/common/input_error.hpp"
#include "gapf/detect/nms.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <tuple>

namespace gapf::detect {

TilingConfig parseTiling(const std::string& text) {
  TilingConfig cfg;
  if (text == "off") return cfg;
  if (text == "auto") {
    cfg.mode = TilingConfig::Mode::Auto;
    return cfg;
  }
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &c, &x, &r, &extra) == 3 && x == 'x' && c >= 1 && r >= 1 && c <= 16 &&
      r <= 16) {
    cfg.mode = TilingConfig::Mode::Grid;
    cfg.cols = c;
    cfg.rows = r;
    return cfg;
  }
  throw InputError("--tiles: expected off, auto or CxR (1 to 16 each, e.g. 3x2), got '" + text + "'");
}

std::string toString(const TilingConfig& cfg) {
  switch (cfg.mode) {
    case TilingConfig::Mode::Off: return "off";
    case TilingConfig::Mode::Auto: return "auto";
    case TilingConfig::Mode::Grid: return std::to_string(cfg.cols) + "x" + std::to_string(cfg.rows);
  }
  return "off";
}

namespace {

// n tiles of length t over [0, total): evenly spaced starts, first at 0, last ending at total.
std::vector<int> starts(int total, int t, int n) {
  std::vector<int> s(n, 0);
  for (int k = 1; k < n; ++k) s[k] = static_cast<int>(std::lround(double(k) * (total - t) / (n - 1)));
  return s;
}

// Fewest tiles of length t with overlap fraction ov covering total.
int countFor(int total, int t, double ov) {
  if (t >= total) return 1;
  const double step = t * (1.0 - ov);
  return 1 + static_cast<int>(std::ceil((total - t) / step - 1e-9));
}

struct Item {
  Detection det;
  int source = -1;     // tile index, -1 = whole frame
  unsigned seams = 0;  // inner tile edges the box ends at: 1 left, 2 top, 4 right, 8 bottom
};

bool tieOrder(const Detection& a, const Detection& b) {
  if (a.score != b.score) return a.score > b.score;
  return std::tie(a.box.x1, a.box.y1, a.box.x2, a.box.y2, a.class_id) <
         std::tie(b.box.x1, b.box.y1, b.box.x2, b.box.y2, b.class_id);
}

float area(const BoxXYXY& b) { return std::max(0.f, b.x2 - b.x1) * std::max(0.f, b.y2 - b.y1); }

float intersection(const BoxXYXY& a, const BoxXYXY& b) {
  const float w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1), h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  return w > 0 && h > 0 ? w * h : 0.f;
}

// Overlap of [a0, a1] and [b0, b1] over the shorter of the two.
double overlap1d(float a0, float a1, float b0, float b1) {
  const double inter = std::min(a1, b1) - std::max(a0, b0);
  const double shorter = std::min(a1 - a0, b1 - b0);
  return shorter > 0 ? std::max(0.0, inter) / shorter : 0.0;
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

std::vector<cv::Rect> tileGrid(cv::Size frame, cv::Size input, const TilingConfig& cfg) {
  if (cfg.mode == TilingConfig::Mode::Off || frame.width <= 0 || frame.height <= 0) return {};
  const double ov = std::clamp(cfg.overlap, 0.0, 0.9);
  int cols = cfg.cols, rows = cfg.rows, tw = 0, th = 0;
  if (cfg.mode == TilingConfig::Mode::Auto) {
    const double whole = std::min(double(input.width) / frame.width, double(input.height) / frame.height);
    if (whole >= cfg.auto_below_scale) return {};
    // Tiles the shape of the input, scaled by tile_scale when letterboxed into it.
    tw = std::min(frame.width, static_cast<int>(std::lround(input.width / cfg.tile_scale)));
    th = std::min(frame.height, static_cast<int>(std::lround(input.height / cfg.tile_scale)));
    cols = countFor(frame.width, tw, ov);
    rows = countFor(frame.height, th, ov);
  } else {
    // Tile side t with n tiles overlapping by ov: n t - (n - 1) ov t = total.
    tw = std::min(frame.width, static_cast<int>(std::ceil(frame.width / (cols - (cols - 1) * ov))));
    th = std::min(frame.height, static_cast<int>(std::ceil(frame.height / (rows - (rows - 1) * ov))));
  }
  if (cols * rows <= 1) return {};
  std::vector<cv::Rect> tiles;
  for (int y : starts(frame.height, th, rows))
    for (int x : starts(frame.width, tw, cols)) tiles.emplace_back(x, y, tw, th);
  return tiles;
}

std::vector<Detection> mergeTileDetections(const std::vector<std::vector<Detection>>& per_tile,
                                           const std::vector<cv::Rect>& tiles, cv::Size frame,
                                           const std::vector<Detection>& whole_frame, const TilingConfig& cfg,
                                           float iou_threshold, int max_detections) {
  std::vector<Item> items;
  for (std::size_t k = 0; k < per_tile.size() && k < tiles.size(); ++k) {
    const cv::Rect& t = tiles[k];
    const float m = static_cast<float>(cfg.seam_margin);
    const float max_w = static_cast<float>(cfg.max_tile_fraction * t.width);
    const float max_h = static_cast<float>(cfg.max_tile_fraction * t.height);
    for (const auto& d : per_tile[k]) {
      if (cfg.full_frame && (d.box.width() > max_w || d.box.height() > max_h)) continue;
      Item it{d, static_cast<int>(k), 0};
      if (t.x > 0 && d.box.x1 <= t.x + m) it.seams |= 1;
      if (t.y > 0 && d.box.y1 <= t.y + m) it.seams |= 2;
      if (t.x + t.width < frame.width && d.box.x2 >= t.x + t.width - m) it.seams |= 4;
      if (t.y + t.height < frame.height && d.box.y2 >= t.y + t.height - m) it.seams |= 8;
      items.push_back(it);
    }
  }
  // A piece cut by a seam that lies inside a whole-frame box of its class is that object seen
  // entire: the piece goes, whatever its score (its box is wrong by construction).
  items.erase(std::remove_if(items.begin(), items.end(),
                             [&](const Item& it) {
                               if (it.seams == 0) return false;
                               const float a = area(it.det.box);
                               for (const auto& w : whole_frame) {
                                 if (w.class_id == it.det.class_id && a > 0 &&
                                     intersection(it.det.box, w.box) >= cfg.contained * a)
                                   return true;
                               }
                               return false;
                             }),
              items.end());
  for (const auto& d : whole_frame) items.push_back({d, -1, 0});
  // Deterministic order whatever the input order.
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return tieOrder(a.det, b.det); });

  // 1. Seam merge (union-find): a box ending at tile A's right seam and one of tile B ending at B's
  //    left seam (A left of B), same class, meeting across it and aligned along it.
  const int n = static_cast<int>(items.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const float gap = static_cast<float>(2 * cfg.seam_margin);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Item &a = items[i], &b = items[j];
      if (a.source < 0 || b.source < 0 || a.source == b.source || a.det.class_id != b.det.class_id) continue;
      const BoxXYXY &p = a.det.box, &q = b.det.box;
      const bool meet_x = std::min(p.x2, q.x2) - std::max(p.x1, q.x1) >= -gap;
      const bool meet_y = std::min(p.y2, q.y2) - std::max(p.y1, q.y1) >= -gap;
      if (!meet_x || !meet_y) continue;
      // Horizontal neighbours: one ends at a right seam, the other at a left seam, aligned in y.
      const bool lr = ((a.seams & 4) && (b.seams & 1) && p.x1 < q.x1) || ((b.seams & 4) && (a.seams & 1) && q.x1 < p.x1);
      const bool tb = ((a.seams & 8) && (b.seams & 2) && p.y1 < q.y1) || ((b.seams & 8) && (a.seams & 2) && q.y1 < p.y1);
      const bool join = (lr && overlap1d(p.y1, p.y2, q.y1, q.y2) >= cfg.seam_overlap) ||
                        (tb && overlap1d(p.x1, p.x2, q.x1, q.x2) >= cfg.seam_overlap);
      if (join) parent[findRoot(parent, j)] = findRoot(parent, i);
    }
  }
  std::vector<Detection> merged;
  std::vector<int> slot(n, -1);
  for (int i = 0; i < n; ++i) {
    const int r = findRoot(parent, i);
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(merged.size());
      merged.push_back(items[i].det);  // items are by descending score: the root's is the best
      continue;
    }
    BoxXYXY& u = merged[slot[r]].box;
    const BoxXYXY& b = items[i].det.box;
    u = {std::min(u.x1, b.x1), std::min(u.y1, b.y1), std::max(u.x2, b.x2), std::max(u.y2, b.y2)};
  }
  std::stable_sort(merged.begin(), merged.end(), tieOrder);

  // 2. Class-aware NMS, then 3. pieces inside a better box of their class.
  std::vector<Candidate> cands;
  cands.reserve(merged.size());
  for (std::size_t i = 0; i < merged.size(); ++i) {
    Candidate c;
    c.box = merged[i].box;
    c.score = merged[i].score;
    c.class_id = merged[i].class_id;
    c.anchor = static_cast<int>(i);
    cands.push_back(c);
  }
  std::vector<int> keep = nmsClassAware(cands, iou_threshold, 0);
  std::sort(keep.begin(), keep.end());  // back to score order (merged is sorted)
  std::vector<Detection> out;
  for (int k : keep) {
    const Detection& d = merged[k];
    bool inside = false;
    for (const auto& o : out) {
      if (o.class_id != d.class_id) continue;
      const float a = area(d.box);
      if (a > 0 && intersection(d.box, o.box) >= cfg.contained * a) {
        inside = true;
        break;
      }
    }
    if (!inside) out.push_back(d);
    if (max_detections > 0 && static_cast<int>(out.size()) >= max_detections) break;
  }
  return out;
}

std::vector<Detection> detectTiled(const Detector& detector, const cv::Mat& bgr, const TilingConfig& cfg,
                                   DetectTiming* timing) {
  const std::vector<cv::Rect> tiles = tileGrid(bgr.size(), detector.info().input_size, cfg);
  if (tiles.empty()) return detector.detectWhole(bgr, timing);
  DetectTiming sum{0, 0, 0, 0};
  auto add = [&](const DetectTiming& t) {
    sum.preprocess_ms += t.preprocess_ms;
    sum.forward_ms += t.forward_ms;
    sum.postprocess_ms += t.postprocess_ms;
    sum.forwards += t.forwards;
  };
  std::vector<std::vector<Detection>> per_tile;
  per_tile.reserve(tiles.size());
  for (const cv::Rect& t : tiles) {
    DetectTiming tt;
    std::vector<Detection> d = detector.detectWhole(bgr(t), &tt);
    add(tt);
    for (auto& e : d) {
      e.box.x1 += t.x;
      e.box.x2 += t.x;
      e.box.y1 += t.y;
      e.box.y2 += t.y;
    }
    per_tile.push_back(std::move(d));
  }
  std::vector<Detection> whole;
  if (cfg.full_frame) {
    DetectTiming tt;
    whole = detector.detectWhole(bgr, &tt);
    add(tt);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Detection> out = mergeTileDetections(per_tile, tiles, bgr.size(), whole, cfg,
                                                   detector.config().iou_threshold, detector.config().max_detections);
  sum.postprocess_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (timing) *timing = sum;
  return out;
}

}  // namespace gapf::detect
