// The path document `gapf export` and `gapf plot` read (pipeline::loadPathDocument).
#include "fuzz_util.hpp"
#include "gapf/pipeline/export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".json", [](const std::filesystem::path& file) { (void)gapf::pipeline::loadPathDocument(file); });
}
