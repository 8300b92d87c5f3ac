#pragma once
// Tiled inference for large frames. A 4K frame letterboxed into a 640 input is shrunk 6x, which
// takes poles and signs below the few pixels the model needs; overlapping tiles, each letterboxed
// on its own, keep them larger. Detections of all tiles (and of the whole frame, for objects larger
// than a tile) are merged: boxes cut by a tile seam are joined, then duplicates are suppressed.
#include "gapf/detect/detector.hpp"
#include "gapf/detect/tiling_config.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gapf::detect {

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

// detector.detectWhole on each tile (and the whole frame), merged; detectWhole alone when
// tileGrid gives no tiles. Detector::detect calls it when its config().tiling asks for tiles.
std::vector<Detection> detectTiled(const Detector& detector, const cv::Mat& bgr, const TilingConfig& cfg,
                                   DetectTiming* timing = nullptr);

}  // namespace gapf::detect
