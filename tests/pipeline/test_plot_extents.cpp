// `gapf plot` on documents at the edges of what it draws: no obstacles, one waypoint, a 3 km
// line, a waypoint 1e4 m from the rest. Each gives both pictures with the path on them, and a
// canvas however flat still holds the legend.
#include "export_test_util.hpp"
#include "gapf_cli.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>

namespace gapf::pipeline {
namespace {

using nlohmann::json;

json document(const std::vector<std::array<double, 3>>& points, bool obstacles) {
  json wps = json::array();
  for (const auto& p : points) wps.push_back({{"enu", {p[0], p[1], p[2]}}, {"stage", "iapf"}});
  json j = {{"format", "gapf.path"}, {"version", 1}, {"status", "exact"}, {"waypoints", wps},
            {"start", {{"enu", {points.front()[0], points.front()[1], points.front()[2]}}}},
            {"goal", {{"enu", {points.back()[0], points.back()[1], points.back()[2]}}}}};
  if (obstacles)
    j["obstacles"] = json::array({{{"id", "t1"}, {"class", "tree"}, {"shape", "column"}, {"base", {5.0, 1.0, 0.0}},
                                   {"r", 0.5}, {"h", 8.0}}});
  else
    j["obstacles"] = json::array();
  return j;
}

// Pixels of the final path's colour (BGR 0, 0, 235) left of the legend.
int pathPixels(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols - 240; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] < 40 && p[1] < 40 && p[2] > 200) ++n;
    }
  return n;
}

void expectBothPictures(const json& j, const std::string& name, int min_path_pixels) {
  SCOPED_TRACE(name);
  const auto dir = test::scratchDir() / name;
  const PathDocument doc = parsePathDocument(j, name + ".json");
  PlotFiles files;
  ASSERT_NO_THROW(files = plotPath(doc, dir));
  for (const auto& f : {files.top, files.side}) {
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_GE(img.rows, 400) << f;  // room for the legend
    EXPECT_GE(pathPixels(img), min_path_pixels) << f;
  }
}

TEST(PlotExtents, NoObstacles) { expectBothPictures(document({{0, 0, 5}, {10, 0, 5}}, false), "empty-map", 50); }

TEST(PlotExtents, OnePointPath) { expectBothPictures(document({{3, 4, 5}}, true), "one-point", 0); }

TEST(PlotExtents, ThreeKilometreLine) {
  expectBothPictures(document({{0, 0, 20}, {1500, 0, 20}, {3000, 0, 20}}, true), "3km", 500);
}

TEST(PlotExtents, OneWaypointTenKilometresAway) {
  expectBothPictures(document({{0, 0, 5}, {10, 0, 5}, {10000, 0, 5}, {12, 0, 5}}, false), "far", 500);
}

// Through the executable: exit 0 and both files.
TEST(PlotExtents, TheCommandWritesBothFiles) {
  const auto dir = test::scratchDir();
  std::ofstream(dir / "line.json") << document({{0, 0, 20}, {3000, 0, 20}}, false).dump();
  const auto r = testing::runGapf("plot --path " + (dir / "line.json").string() + " --out " + (dir / "out").string() + " --stem line");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/line-top.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/line-side.png"));
}

}  // namespace
}  // namespace gapf::pipeline
