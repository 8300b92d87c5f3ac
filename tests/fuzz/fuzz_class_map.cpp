// Class map file (detect::loadClassMap, gapf detect/run --class-map), then every lookup the
// detector makes through it.
#include "fuzz_util.hpp"
#include "gapf/detect/json_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gapf::fuzz::readAsFile(data, size, ".json", [](const std::filesystem::path& file) {
    const gapf::detect::ClassMap map = gapf::detect::loadClassMap(file);
    const std::vector<std::string> names{"tree", "person", "car", "pole", "", "building", "traffic sign"};
    (void)map.unlisted(names);
    for (const auto& n : names) (void)map.map(n);
  });
}
