#include "frame_source.hpp"

#include "gapf/common/input_error.hpp"
#include "image_read.hpp"
#include "text_format.hpp"

#include <algorithm>
#include <set>
#include <system_error>

namespace gapf::pipeline {
namespace fs = std::filesystem;

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool unreadableStatus(const fs::path& p) {
  std::error_code ec;
  (void)fs::status(p, ec);
  return static_cast<bool>(ec) && ec != std::errc::no_such_file_or_directory;
}

bool isImage(const fs::path& p) {
  static const std::set<std::string> ext{".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff"};
  return ext.count(text::lower(p.extension().string())) > 0;
}

bool isVideo(const fs::path& p) {
  static const std::set<std::string> ext{".mp4", ".mov", ".avi", ".mkv", ".m4v", ".mpg", ".mpeg"};
  return ext.count(text::lower(p.extension().string())) > 0;
}

std::vector<fs::path> sortedEntries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

FrameSource::FrameSource(const SequenceInput& in) : in_(in) {
  if (!in.video.empty()) {
    cap_.open(in.video.string());
    if (!cap_.isOpened()) throw InputError(in.video.string() + ": cannot open the video (OpenCV videoio)");
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    total_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
  } else {
    for (const auto& e : sortedEntries(in.frames_dir))
      if (isImage(e) && (isFile(e) || unreadableStatus(e))) files_.push_back(e);
    total_ = static_cast<int>(files_.size());
  }
}

std::string FrameSource::name(int i) const {
  if (isVideo()) return in_.video.filename().string() + "#" + std::to_string(i);
  return files_[static_cast<size_t>(i)].filename().string();
}

bool FrameSource::pass(int i) {
  if (isVideo()) {
    if (!(total_ <= 0 || i < total_)) return false;
    ++grabbed_;
    return cap_.grab() || total_ > 0;
  }
  return i < total_;
}

bool FrameSource::decode(int i, cv::Mat& bgr, std::string& why) {
  why = "unreadable image";
  if (isVideo()) {
    if (total_ > 0 && i >= total_) return false;
    bool got = false;
    try {
      ++grabbed_;
      got = cap_.grab() && cap_.retrieve(bgr);  // retrieve copies: bgr is the caller's own
    } catch (const cv::Exception& e) {  // this frame's decoder failure
      why = "not decodable: " + e.err;
      bgr.release();
      return true;
    }
    if (!got) {
      if (total_ <= 0) return false;  // unknown length: the stream ended
      bgr.release();
    }
    return true;
  }
  if (i >= total_) return false;
  bgr = readFrameImage(files_[static_cast<size_t>(i)], why);
  return true;
}

// Every frame before i was grabbed once, whether passed or decoded (retrieve only converts), so
// after reopening, i grabs leave the decoder where it was then. Their outcomes were had already.
void FrameSource::rewind(int i) {
  if (!isVideo() || grabbed_ == i) return;
  cap_.open(in_.video.string());
  if (!cap_.isOpened()) throw InputError(in_.video.string() + ": cannot reopen the video (OpenCV videoio)");
  for (grabbed_ = 0; grabbed_ < i; ++grabbed_) {
    try {
      (void)cap_.grab();
    } catch (const cv::Exception&) {  // that frame's failure, reported when it was read
    }
  }
}

}  // namespace gapf::pipeline
