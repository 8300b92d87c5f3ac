// Mission JSON (`gapf run --mission`).
#include "fuzz_util.hpp"
#include "gapf/pipeline/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".json", [](const std::filesystem::path& file) { (void)gapf::pipeline::loadMissionFile(file.string()); });
}
