// The camera track of a `gapf run` document (path.json telemetry.camera_track_enu) in the top-view
// plot and in the HTML viewer.
#include "export_test_util.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

using namespace gapf;
using namespace gapf::pipeline;

namespace {
int countColour(const cv::Mat& bgr, cv::Vec3b c, int tol) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol) ++n;
    }
  return n;
}
const cv::Vec3b kCamera{0, 200, 200};
}  // namespace

TEST(PlotTrack, TopViewShowsTheCameraTrack) {
  PathDocument doc = test::complexRaw();
  const auto dir = test::scratchDir();
  const PlotFiles without = plotPath(doc, dir / "without");
  nlohmann::json track = nlohmann::json::array();
  for (int i = 0; i <= 20; ++i) track.push_back({2.0 + i * 1.5, 3.0 + i * 1.2, 30.0});
  doc.json["telemetry"] = {{"source", "t.srt"}, {"camera_track_enu", track}};
  const PlotFiles with = plotPath(doc, dir / "with");
  const cv::Mat top0 = cv::imread(without.top.string()), top1 = cv::imread(with.top.string());
  const cv::Mat side1 = cv::imread(with.side.string());
  EXPECT_LT(countColour(top0, kCamera, 4), 5);
  EXPECT_GT(countColour(top1, kCamera, 4), 150) << "camera track and its legend entry";
  EXPECT_LT(countColour(side1, kCamera, 4), 5) << "top view only";
  // The viewer embeds the document and draws the track when it is there.
  const std::string html = renderViewerHtml(doc);
  EXPECT_NE(html.find("camera_track_enu"), std::string::npos);
  EXPECT_NE(html.find("CAMERA_COLOUR"), std::string::npos);
}
