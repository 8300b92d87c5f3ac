// The overlay video of a `gapf detect --annotate` run (MJPG .avi, OpenCV's own writer).
#include "gapf/common/input_error.hpp"
#include "export_test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>

namespace gapf::pipeline {
namespace {

// A detect output folder with `n` annotated frames of distinct grey levels.
std::filesystem::path fakeDetectRun(const std::filesystem::path& dir, int n, bool annotated = true) {
  std::filesystem::create_directories(dir / "annotated");
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    const std::string name = "annotated/f" + std::to_string(i) + ".jpg";
    cv::imwrite((dir / name).string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(40 + 50 * i)));
    nlohmann::json f = {{"index", i}, {"source", "frames/f" + std::to_string(i) + ".png"}, {"json", "f.json"}, {"detections", 0}};
    if (annotated) f["annotated"] = name;
    frames.push_back(f);
  }
  std::ofstream(dir / "summary.json") << nlohmann::json{{"format", "gapf.detect-summary/1"}, {"frames", frames}}.dump();
  return dir / "summary.json";
}

TEST(OverlayVideo, WritesEveryFrameInOrder) {
  const auto dir = test::scratchDir();
  const auto summary = fakeDetectRun(dir / "run", 4);
  const auto avi = dir / "overlay.avi";
  EXPECT_EQ(writeOverlayVideo(summary, avi, 5.0), 4u);
  cv::VideoCapture cap(avi.string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) {
    EXPECT_EQ(f.cols, 160);
    EXPECT_EQ(f.rows, 120);
    EXPECT_NEAR(cv::mean(f)[1], 40 + 50 * frames, 6.0) << "frame " << frames;
    ++frames;
  }
  EXPECT_EQ(frames, 4);
}

TEST(OverlayVideo, NeedsAnnotatedFrames) {
  const auto dir = test::scratchDir();
  const auto summary = fakeDetectRun(dir / "run", 2, false);
  const auto avi = dir / "overlay.avi";
  try {
    writeOverlayVideo(summary, avi);
    ADD_FAILURE() << "no error";
  } catch (const gapf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--annotate"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(avi));
  EXPECT_THROW(writeOverlayVideo(dir / "missing.json", avi), gapf::InputError);
}

}  // namespace
}  // namespace gapf::pipeline
