#pragma once
// ExifTool's printed values of the real DJI photos (tests/data/real-dev/dji-photos.exiftool.txt,
// `exiftool -n -G1 -a -s ...`, the command in its header): file name -> tag -> value text.
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

namespace gapf::testing {

using ExiftoolValues = std::map<std::string, std::map<std::string, std::string>>;

inline ExiftoolValues readExiftoolReference(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  ExiftoolValues out;
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0 || line.empty()) continue;
    if (line.rfind("======== ", 0) == 0) {
      current = std::filesystem::path(line.substr(9)).filename().string();
      continue;
    }
    // "[Group]         Tag                             : value"
    const auto close = line.find(']');
    const auto colon = line.find(" : ");
    if (current.empty() || close == std::string::npos || colon == std::string::npos) continue;
    std::string tag = line.substr(close + 1, colon - close - 1);
    tag.erase(0, tag.find_first_not_of(' '));
    tag.erase(tag.find_last_not_of(' ') + 1);
    out[current][line.substr(1, close - 1) + ":" + tag] = line.substr(colon + 3);
  }
  return out;
}

}  // namespace gapf::testing
