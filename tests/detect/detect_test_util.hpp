#pragma once
// Helpers shared by the detect tests (header only; each test file is its own executable).
#include "gapf/detect/decode.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

#include <filesystem>
#include <string>

namespace gapf::detect::testing {

inline std::filesystem::path fixture(const std::string& name) {
  return std::filesystem::path(GAPF_TEST_DATA_DIR) / "detect" / name;
}

// The deterministic frame of tools/detect-fixtures/make_fixtures.py (test_frame_rgb), as BGR.
inline cv::Mat testFrameBgr(int h, int w) {
  cv::Mat bgr(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      auto& px = bgr.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {  // c = RGB channel; BGR stores it at 2 - c
        px[2 - c] = static_cast<unsigned char>((y * 13 + x * 7 + c * 50 + (x * y) % 17) % 256);
      }
    }
  }
  return bgr;
}

// Each corner of `box` within `tol` of (x1, y1)-(x2, y2).
inline ::testing::AssertionResult boxNear(const BoxXYXY& box, double x1, double y1, double x2, double y2, double tol) {
  const double got[4] = {box.x1, box.y1, box.x2, box.y2}, want[4] = {x1, y1, x2, y2};
  const char* names[4] = {"x1", "y1", "x2", "y2"};
  bool ok = true;
  std::string what;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(got[i] - want[i]) <= tol) continue;
    ok = false;
    what += std::string(" ") + names[i] + " " + std::to_string(got[i]) + " (want " + std::to_string(want[i]) + ")";
  }
  if (ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "box off by more than " << tol << ":" << what;
}

}  // namespace gapf::detect::testing
