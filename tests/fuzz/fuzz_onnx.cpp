// The ONNX inspector (detect::prepareOnnxModel): protobuf parse, checks and the head cut, up to
// the bytes handed to OpenCV (which the Detector, not this, calls).
#include "fuzz_util.hpp"
#include "gapf/detect/onnx_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".onnx", [](const std::filesystem::path& file) { (void)gapf::detect::prepareOnnxModel(file); });
}
