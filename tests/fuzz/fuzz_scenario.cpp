// Scenario JSON (planning::loadScenario, what `gapf plan --scenario` reads).
#include "fuzz_util.hpp"
#include "gapf/planning/json_adapter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".json", [](const std::filesystem::path& file) { (void)gapf::planning::loadScenario(file); });
}
