#include "image_read.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>
#include <vector>

namespace gapf::pipeline {

std::string frameFailure(const std::function<void()>& work) {
  try {
    work();
    return "";
  } catch (const cv::Exception& e) {
    return "OpenCV: " + (e.err.empty() ? std::string(e.what()) : e.err);
  } catch (const std::bad_alloc&) {
    return "out of memory";
  }
}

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
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    why = std::string("cannot read the file") + (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string());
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
  // A decoder refusal (an image above CV_IO_MAX_IMAGE_PIXELS, a corrupt header OpenCV throws
  // on) or no memory for the pixels is this frame's failure, not the batch's.
  cv::Mat bgr;
  try {
    if (!bytes.empty()) bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    why = "not decodable: " + (e.err.empty() ? std::string("OpenCV error") : e.err);
    return {};
  } catch (const std::bad_alloc&) {
    why = "not decodable: out of memory for its pixels";
    return {};
  }
  if (bgr.empty()) why = "not a readable image";
  return bgr;
}

}  // namespace gapf::pipeline
