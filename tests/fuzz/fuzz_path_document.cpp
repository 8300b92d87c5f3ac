// The path document `gapf export` and `gapf plot` read (pipeline::loadPathDocument).
#include "fuzz_util.hpp"
#include "gapf/pipeline/export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = gapf::fuzz::inputFile(data, size, ".json");
  try {
    (void)gapf::pipeline::loadPathDocument(file);
  } catch (const std::exception&) {
  }
  return 0;
}
