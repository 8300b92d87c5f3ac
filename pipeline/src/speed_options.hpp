#pragma once
// The detector's speed options, shared by gapf detect and gapf run: --tiles, --rect, --threads.
// --rect is the declared setting `rect` (detect/src/params.cpp); --tiles is a grammar
// (off|auto|CxR, parseTiling) and --threads OpenCV's process-wide pool, so they are written here.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/params.hpp"
#include "cli_params.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include <string>

namespace gapf::pipeline {

inline void addDetectorSpeedOptions(CLI::App& sub, DeclaredOptions& detector, std::string& tiles, int& threads) {
  sub.add_option("--tiles", tiles,
                 "Tiled inference for large frames: off, auto (frames whose letterbox scale into the network "
                 "input is below 0.3, e.g. 2.7K/4K at 640: tiles scaled >= 0.5, 15% overlap, plus the whole frame) "
                 "or CxR (e.g. 3x2)")
      ->capture_default_str();
  detector.add(sub, detect::DetectorConfig{}, {"rect"});
  sub.add_option("--threads", threads, "Threads of the network's forward pass (cv::setNumThreads; 0 = OpenCV's choice)")
      ->check(CLI::Range(0, 1024));
}

// --tiles sets the tiling's mode and grid; its tuning numbers stay (a --config file's).
inline void applyDetectorSpeedOptions(detect::DetectorConfig& cfg, const std::string& tiles, int threads) {
  const detect::TilingConfig mode = detect::parseTiling(tiles);
  cfg.tiling.mode = mode.mode;
  cfg.tiling.cols = mode.cols;
  cfg.tiling.rows = mode.rows;
  if (threads > 0) cv::setNumThreads(threads);  // process-wide: OpenCV has one thread pool
}

}  // namespace gapf::pipeline
