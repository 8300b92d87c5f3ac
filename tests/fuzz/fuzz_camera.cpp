// Camera intrinsics file (mapping::loadCameraFile).
#include "fuzz_util.hpp"
#include "gapf/mapping/camera_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".json", [](const std::filesystem::path& file) {
    const gapf::CameraIntrinsics k = gapf::mapping::loadCameraFile(file);
    (void)k.ray({k.cx, k.cy});
  });
}
