// Overlay video of a `gapf detect --annotate` run: its annotated frames, in summary order, as an
// MJPG .avi through OpenCV's built-in Motion-JPEG writer (needs no FFmpeg/GStreamer encoder).
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/pipeline/export.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <stdexcept>

namespace gapf::pipeline {

std::size_t writeOverlayVideo(const std::filesystem::path& detect_summary, const std::filesystem::path& out_avi,
                              double fps) {
  if (!(fps > 0.0)) throw InputError("overlay video: fps must be > 0");
  if (!std::filesystem::exists(detect_summary))
    throw InputError(detect_summary.string() + ": no such detect summary");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(detect_summary));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(detect_summary.string() + ": not valid JSON: " + e.what());
  }
  if (!j.is_object() || j.value("format", std::string()) != "gapf.detect-summary/1")
    throw InputError(detect_summary.string() + ": format: expected 'gapf.detect-summary/1'");
  if (!j.contains("frames") || !j.at("frames").is_array())
    throw InputError(detect_summary.string() + ": frames: must be an array");
  const std::filesystem::path base = detect_summary.parent_path();
  std::vector<std::filesystem::path> images;
  for (size_t i = 0; i < j.at("frames").size(); ++i) {
    const auto& f = j.at("frames")[i];
    if (!f.is_object() || !f.contains("annotated") || !f.at("annotated").is_string())
      throw InputError(detect_summary.string() + ": frames[" + std::to_string(i) +
                                  "].annotated: missing (run gapf detect with --annotate)");
    images.push_back(base / f.at("annotated").get<std::string>());
  }
  if (images.empty()) throw InputError(detect_summary.string() + ": frames: no frames to write");

  size_t written = 0;
  writeFileAtomicallyVia(out_avi, [&](const std::filesystem::path& tmp) {
    // OpenCV chooses the container by extension: write <tmp>.avi, then hand <tmp> back.
    const std::filesystem::path avi = tmp.string() + ".avi";
    cv::VideoWriter writer;
    cv::Size size;
    for (const auto& file : images) {
      cv::Mat frame = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (frame.empty()) throw InputError(file.string() + ": cannot read the annotated frame");
      if (!writer.isOpened()) {
        size = frame.size();
        if (!writer.open(avi.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size))
          throw std::runtime_error(out_avi.string() + ": cannot open the MJPG writer");
      }
      if (frame.size() != size) cv::resize(frame, frame, size, 0, 0, cv::INTER_AREA);
      writer.write(frame);
      ++written;
    }
    writer.release();
    std::filesystem::rename(avi, tmp);
  });
  log::info("overlay video {}: {} frames at {} fps", out_avi.string(), written, fps);
  return written;
}

}  // namespace gapf::pipeline
