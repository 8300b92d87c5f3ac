#include "image_read.hpp"

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <iterator>
#include <vector>

namespace gapf::pipeline {

bool truncatedJpeg(const std::vector<unsigned char>& b) {
  if (b.size() < 2 || b[0] != 0xFF || b[1] != 0xD8) return false;  // not a JPEG
  size_t last_sos = 0, last_eoi = 0;
  bool sos = false, eoi = false;
  for (size_t i = 2; i + 1 < b.size(); ++i) {
    if (b[i] != 0xFF) continue;
    if (b[i + 1] == 0xDA) last_sos = i, sos = true;
    else if (b[i + 1] == 0xD9) last_eoi = i, eoi = true;
  }
  return !sos || !eoi || last_eoi < last_sos;
}

cv::Mat readFrameImage(const std::filesystem::path& file, std::string& why) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    why = "cannot read the file";
    return {};
  }
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    why = "cannot read the file";
    return {};
  }
  if (truncatedJpeg(bytes)) {
    why = "truncated JPEG: no end-of-image marker after the last scan";
    return {};
  }
  cv::Mat bgr = bytes.empty() ? cv::Mat() : cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) why = "not a readable image";
  return bgr;
}

}  // namespace gapf::pipeline
