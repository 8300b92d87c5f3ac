#pragma once
// The detector's speed options, shared by gapf detect and gapf run: --tiles, --rect, --threads.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include <string>

namespace gapf::pipeline {

inline void addDetectorSpeedOptions(CLI::App& sub, std::string& tiles, bool& rect, int& threads) {
  sub.add_option("--tiles", tiles,
                 "Tiled inference for large frames: off, auto (frames whose letterbox scale into the network "
                 "input is below 0.3, e.g. 2.7K/4K at 640: tiles scaled >= 0.5, 15% overlap, plus the whole frame) "
                 "or CxR (e.g. 3x2)")
      ->capture_default_str();
  sub.add_flag("--rect", rect,
               "Pad the letterboxed frame only to a multiple of 32 (a 16:9 frame runs at 640x384, not 640x640)");
  sub.add_option("--threads", threads, "Threads of the network's forward pass (cv::setNumThreads; 0 = OpenCV's choice)")
      ->check(CLI::Range(0, 1024));
}

inline void applyDetectorSpeedOptions(detect::DetectorConfig& cfg, const std::string& tiles, bool rect, int threads) {
  cfg.tiling = detect::parseTiling(tiles);
  cfg.rect_input = rect;
  if (threads > 0) cv::setNumThreads(threads);  // process-wide: OpenCV has one thread pool
}

}  // namespace gapf::pipeline
