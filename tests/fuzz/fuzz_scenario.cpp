// Scenario JSON (planning::loadScenario, what `gapf plan --scenario` reads).
#include "fuzz_util.hpp"
#include "gapf/planning/json_adapter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = gapf::fuzz::inputFile(data, size, ".json");
  try {
    (void)gapf::planning::loadScenario(file);
  } catch (const std::exception&) {
  }
  return 0;
}
