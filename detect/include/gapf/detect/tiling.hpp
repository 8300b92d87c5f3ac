#pragma once
// Tiled inference for large frames. A 4K frame letterboxed into a 640 input is shrunk 6x, which
// takes poles and signs below the few pixels the model needs; overlapping tiles, each letterboxed
// on its own, keep them larger. Detections of all tiles (and of the whole frame, for objects larger
// than a tile) are merged: boxes cut by a tile seam are joined, then duplicates are suppressed.
#include "gapf/detect/detector.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gapf::detect {

struct TilingConfig {
  enum class Mode { Off, Auto, Grid };
  Mode mode = Mode::Off;
  int cols = 0, rows = 0;          // Grid: the tile grid
  // Auto: tile only frames whose whole-frame letterbox scale is below this (with a 640 input:
  // frames longer than 2133 px, i.e. 2.7K and 4K, not 1080p), with the fewest tiles that scale
  // each tile by at least tile_scale.
  double auto_below_scale = 0.3;
  double tile_scale = 0.5;
  double overlap = 0.15;           // neighbouring tiles share this fraction of a tile's side
  bool full_frame = true;          // also detect on the whole frame (objects larger than a tile)
  // Seam merge: same-class boxes of different tiles that both end at the shared seam (within
  // seam_margin of a tile's inner edge, in tile pixels), overlapping or touching across it and
  // overlapping by at least seam_overlap of the shorter extent along it, become their union.
  double seam_margin = 4.0;
  double seam_overlap = 0.5;
  // After NMS (the detector's IoU), a box that lies at least this fraction inside a higher-scored
  // box of its class is dropped (a piece of an object another tile or the whole frame saw entire).
  double contained = 0.8;
};

// "off", "auto", or "CxR" (e.g. "3x2"); throws InputError otherwise.
TilingConfig parseTiling(const std::string& text);
std::string toString(const TilingConfig& cfg);

// The tiles (frame pixels) for a frame; empty = no tiling (Off, or Auto on a frame small enough).
// Tiles cover the frame, neighbours overlap by `overlap` of a tile's side, and are evenly spaced.
std::vector<cv::Rect> tileGrid(cv::Size frame, cv::Size input, const TilingConfig& cfg);

// Merges per-tile detections (already in frame pixels; per_tile[k] from tiles[k]) and the
// whole-frame detections. iou: NMS threshold (class-aware); max_detections <= 0: no limit.
// Result sorted by descending score (ties: by box, then class), so it is deterministic.
std::vector<Detection> mergeTileDetections(const std::vector<std::vector<Detection>>& per_tile,
                                           const std::vector<cv::Rect>& tiles, cv::Size frame,
                                           const std::vector<Detection>& whole_frame, const TilingConfig& cfg,
                                           float iou, int max_detections);

// detector.detect on each tile (and the whole frame), merged. Falls back to detector.detect when
// tileGrid gives no tiles.
std::vector<Detection> detectTiled(const Detector& detector, const cv::Mat& bgr, const TilingConfig& cfg);

}  // namespace gapf::detect
