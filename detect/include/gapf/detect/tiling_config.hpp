#pragma once
// Settings of tiled inference (tiling.hpp), part of DetectorConfig.
#include <string>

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
  // With full_frame: a tile's box longer than this fraction of the tile's side (in x or in y) is
  // dropped; such an object is large in the whole frame too, which sees it entire, while a tile
  // sees a piece of it, or parts of it (roof sections of a building) as objects of their own.
  double max_tile_fraction = 0.6;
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

}  // namespace gapf::detect
