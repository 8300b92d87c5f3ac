// Camera intrinsics file (mapping::loadCameraFile).
#include "fuzz_util.hpp"
#include "gapf/mapping/camera_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = gapf::fuzz::inputFile(data, size, ".json");
  try {
    const gapf::CameraIntrinsics k = gapf::mapping::loadCameraFile(file);
    (void)k.ray({k.cx, k.cy});
  } catch (const std::exception&) {
  }
  return 0;
}
