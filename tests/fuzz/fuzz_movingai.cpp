// Moving AI 3D benchmark files (.3dmap and .3dscen; the first byte picks which).
#include "fuzz_util.hpp"
#include "gapf/world/movingai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool map = data[0] & 1;
  const auto file = gapf::fuzz::inputFile(data + 1, size - 1, map ? ".3dmap" : ".3dscen");
  try {
    if (map) (void)gapf::world::loadMovingAiMap(file);
    else (void)gapf::world::loadMovingAiScenario(file);
  } catch (const std::exception&) {
  }
  return 0;
}
