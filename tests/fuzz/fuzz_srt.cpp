// DJI SRT telemetry (mapping::loadSrt, the reader `gapf run` uses for .srt files).
#include "fuzz_util.hpp"
#include "gapf/mapping/telemetry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = gapf::fuzz::inputFile(data, size, ".srt");
  try {
    gapf::mapping::SrtConfig cfg;
    cfg.allow_truncated_last_block = size > 0 && (data[0] & 1);
    auto track = gapf::mapping::loadSrt(file, cfg);
    track.resolve(gapf::mapping::geoFrameFor(track));
  } catch (const std::exception&) {
  }
  return 0;
}
