// The one declaration of the detector's settings (params.hpp): key, range, doc. The order of the
// lines is the order the JSON reader checks them in, and the README table's. The docs are the
// help texts of gapf detect's and gapf run's options of the same name.
#include "gapf/detect/params.hpp"


namespace gapf::detect {

void visitParams(ParamVisitor& v, TilingConfig& c) {
  v("auto_below_scale", c.auto_below_scale, kPositive,
    "--tiles auto tiles only frames whose whole-frame letterbox scale is below this");
  v("tile_scale", c.tile_scale, kPositive, "--tiles auto: the fewest tiles that each scale by at least this");
  v("overlap", c.overlap, Range{0.0, 0.9}, "neighbouring tiles share this fraction of a tile's side");
  v("full_frame", c.full_frame, "also detect on the whole frame (objects larger than a tile)");
  v("max_tile_fraction", c.max_tile_fraction, kFraction,
    "with full_frame: a tile's box longer than this fraction of the tile's side is dropped");
  v("seam_margin", c.seam_margin, kNonNegative, "[px] boxes ending this close to a shared seam may be joined");
  v("seam_overlap", c.seam_overlap, kUnitInterval, "... when they overlap by this fraction of the shorter extent along it");
  v("contained", c.contained, kFraction, "a box at least this fraction inside a higher-scored one of its class is dropped");
}

void visitParams(ParamVisitor& v, DetectorConfig& c) {
  v("conf", c.conf_threshold, Range{0.0, 0.999}, "Detection score threshold");
  v("iou", c.iou_threshold, Range{0.01, 1.0}, "NMS IoU threshold");
  v("max_detections", c.max_detections, Range{0.0, 1e6, false, "0: no limit"}, "detections kept per frame, after NMS");
  v("keep_discarded", c.keep_discarded, "Also report classes the class map discards (obstacle_class null)");
  v("pad_value", c.pad_value, Range{0.0, 255.0}, "letterbox border gray level (ultralytics)");
  v("fuse_silu", c.fuse_silu, "run each SiLU as one activation fused into its convolution (README \"Speed\")");
  v("rect", c.rect_input,
    "Pad the letterboxed frame only to a multiple of 32 (a 16:9 frame runs at 640x384, not 640x640)");
  v("tiling", c.tiling, "tiled inference's tuning (README \"Large frames\"); the mode is --tiles");
}

std::string detectorSettingsMarkdown() {
  return generatedTableNote("detect/src/params.cpp", "detect", "detector_params") + paramTableHeader("key (in `--config`'s `detect`)") +
         paramTableRows(DetectorConfig{});
}

}  // namespace gapf::detect
