// Mission JSON (`gapf run --mission`).
#include "fuzz_util.hpp"
#include "gapf/pipeline/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = gapf::fuzz::inputFile(data, size, ".json");
  try {
    (void)gapf::pipeline::loadMissionFile(file.string());
  } catch (const std::exception&) {
  }
  return 0;
}
