#pragma once
// The detector model the tests run: the bundled one, or the one GAPF_TEST_MODEL names (a candidate
// model while developing it).
#include <cstdlib>
#include <filesystem>

namespace gapf::testing {

inline std::filesystem::path testModelPath() {
  const char* candidate = std::getenv("GAPF_TEST_MODEL");
  return candidate != nullptr ? std::filesystem::path(candidate) : std::filesystem::path(GAPF_SOURCE_DIR) / "models/gapf-yolov8n.onnx";
}

}  // namespace gapf::testing
