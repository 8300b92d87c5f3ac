#pragma once
// The frames of one `gapf run` sequence as read from disk (images in name order, or a video's
// frames), for the read-ahead (gapf/pipeline/read_ahead.hpp), and the file queries discovery
// shares with it.
#include "gapf/pipeline/read_ahead.hpp"
#include "gapf/pipeline/run.hpp"

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace gapf::pipeline {

// Status queries that never throw: a symlink loop or an unreadable entry in an input folder is
// no file here (a frame name among them is still listed, and skipped with the reason when it is
// read).
bool isFile(const std::filesystem::path& p);
bool unreadableStatus(const std::filesystem::path& p);  // status fails, and not for a missing entry
bool isImage(const std::filesystem::path& p);           // by extension: .jpg .jpeg .png .bmp .tif .tiff
bool isVideo(const std::filesystem::path& p);           // by extension: .mp4 .mov .avi .mkv .m4v .mpg .mpeg
std::vector<std::filesystem::path> sortedEntries(const std::filesystem::path& dir);

// Only the reader (run's read-ahead thread, or the caller when it is off) calls pass, decode and
// rewind; has, name, total, fps and isVideo read only what the constructor set, so the caller may
// ask them meanwhile.
class FrameSource : public SequentialFrames<cv::Mat> {
 public:
  // Throws InputError for a video OpenCV cannot open.
  explicit FrameSource(const SequenceInput& in);
  int total() const { return total_; }  // 0 or less: a video of unknown length
  double fps() const { return fps_; }
  bool isVideo() const { return !in_.video.empty(); }
  std::string name(int i) const;  // the file name, or "<video file name>#i"
  bool has(int i) const override { return isVideo() ? total_ <= 0 || i < total_ : i < total_; }
  // Past frame i without converting it (a video's grab(): demuxed and decoded, not converted to
  // BGR). False at the end.
  bool pass(int i) override;
  // False at the end of a video. An unreadable frame gives an empty image and why ("not
  // decodable: ...", readFrameImage's reasons).
  bool decode(int i, cv::Mat& bgr, std::string& why) override;
  // Image files are read by name; a video is reopened and grabbed up to frame i.
  void rewind(int i) override;

 private:
  const SequenceInput& in_;
  cv::VideoCapture cap_;
  std::vector<std::filesystem::path> files_;
  int total_ = 0;
  double fps_ = 0.0;
  int grabbed_ = 0;  // grab() calls since the video was opened
};

}  // namespace gapf::pipeline
