#pragma once
// gapf::detect throws gapf::InputError (gapf/common/input_error.hpp) for everything a user can fix:
// a missing or unreadable model, a file that is not ONNX, a model that is not a YOLOv8 detector, an
// operator OpenCV 4.6 cannot run, a bad class map or names file. The message always names the file
// and what was found/expected. The old name stays an alias for code outside the module.
#include "gapf/common/input_error.hpp"

namespace gapf::detect {

using DetectError = gapf::InputError;

}  // namespace gapf::detect
