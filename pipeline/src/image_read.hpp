#pragma once
// Reading a frame from an image file, with truncation caught: OpenCV's imread decodes a JPEG
// that stops mid-scan (libjpeg only prints "Premature end of JPEG file" and fills the rest with
// grey), so a half-copied frame would be detected on silently.
#include <opencv2/core.hpp>

#include <filesystem>
#include <functional>
#include <string>

namespace gapf::pipeline {

// The frame as BGR, or an empty Mat with `why` set ("truncated JPEG: no end-of-image marker
// after the last scan", "cannot read the file", "not a readable image").
cv::Mat readFrameImage(const std::filesystem::path& file, std::string& why);

// Runs one frame's work; "" when it succeeded, else why it failed: an OpenCV exception (a DNN
// layer refusing the input, a decoder limit) or no memory. A failure of one frame is skipped
// and counted by run and detect, never the batch's end (exit 3).
std::string frameFailure(const std::function<void()>& work);

// True when `bytes` is a JPEG (SOI marker first) without an end-of-image marker (FF D9) after its
// last start-of-scan (FF DA). Scan data stuffs every FF byte, so neither marker occurs inside it.
bool truncatedJpeg(const std::vector<unsigned char>& bytes);

}  // namespace gapf::pipeline
