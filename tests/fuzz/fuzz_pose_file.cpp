// Pose files, JSON lines and CSV (mapping::loadPoseFile; the first byte picks the extension).
#include "fuzz_util.hpp"
#include "gapf/mapping/telemetry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto file = gapf::fuzz::inputFile(data + 1, size - 1, (data[0] & 1) ? ".csv" : ".jsonl");
  try {
    auto track = gapf::mapping::loadPoseFile(file);
    track.resolve(gapf::mapping::geoFrameFor(track));
    for (const auto& p : track.poses())
      if (p.p_W) (void)gapf::mapping::cameraPoseOf(p);
  } catch (const std::exception&) {
  }
  return 0;
}
