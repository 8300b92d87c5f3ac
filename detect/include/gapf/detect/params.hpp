#pragma once
// The detector's settings declared once (src/params.cpp): one visitParams line per field, its
// JSON key, range and doc; the default is DetectorConfig's initialiser. The declarations drive
// the "detect" section of a --config file (json_io.hpp, readDetectorConfig), the range check of
// the Detector's constructor (an InputError naming the key), the settings table of
// detect/README.md (detectorSettingsMarkdown, checked by tests/detect/test_detector_params.cpp)
// and the options of gapf detect and gapf run that set them (--conf, --iou, --keep-discarded,
// --rect). Machinery: gapf/common/param_visitor.hpp.
//
// Not declared, as they are no single number or flag: names_file (a path, --names), input_size
// (one --imgsz sets width and height, multiples of 32 checked against the model), and the
// tiling mode and grid (--tiles off|auto|CxR, parseTiling); the tiling's tuning numbers are.
#include "gapf/common/param_visitor.hpp"
#include "gapf/detect/detector.hpp"

#include <string>

namespace gapf::detect {

void visitParams(ParamVisitor& v, TilingConfig& c);  // the tuning numbers only (see above)
void visitParams(ParamVisitor& v, DetectorConfig& c);

// The settings table of detect/README.md (between "detector-settings:begin" and "...:end").
std::string detectorSettingsMarkdown();

}  // namespace gapf::detect
