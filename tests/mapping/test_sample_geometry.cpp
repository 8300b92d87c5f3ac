// Mapping alone on the bundled sample: the renderer's exact ground-truth boxes of
// data/sample/flight-01, lifted with its pose file and camera and fused, against the world's
// ground truth. This separates the mapping's share of the accuracy bar from the detector's.
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "quoted_figure.hpp"
#include "scene_truth.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf;
using namespace gapf::mapping;

namespace {

const fs::path kSample = fs::path(GAPF_SOURCE_DIR) / "data/sample/flight-01";

struct SampleMap {
  std::vector<FusedObstacle> fused;
  std::set<std::string> in_view;
};

SampleMap mapExactBoxes() {
  const CameraIntrinsics k = loadCameraFile(kSample / "camera.json");
  TelemetryTrack track = loadPoseFile(kSample / "poses.jsonl");
  track.resolve(std::nullopt);
  ObstacleMapper mapper(k);
  SampleMap out;
  std::ifstream in(kSample / "gt_boxes.jsonl");
  std::string line;
  int index = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const json frame = json::parse(line);  // named: a range-for over a temporary's member dangles
    std::vector<Detection2D> boxes;
    for (const auto& b : frame.at("boxes")) {
      const auto xywh = b.at("box").get<std::vector<double>>();
      boxes.push_back({xywh[0], xywh[1], xywh[0] + xywh[2], xywh[1] + xywh[3],
                       *parseObstacleClass(b.at("cls").get<std::string>()), 0.9});
      out.in_view.insert(b.at("id").get<std::string>());
    }
    mapper.addFrame(index++, cameraPoseOf(track.frame(frame.at("frame").get<std::string>())), boxes);
  }
  out.fused = mapper.obstacles();
  return out;
}

}  // namespace

// Every object in view is mapped, near its true place; a building seen only partly (B4, cut by
// the image border in all its 16 frames) is mapped as the part in view, inside its footprint.
TEST(SampleGeometry, ExactBoxesMapEveryObjectInViewNearItsTruePlace) {
  const auto truth = gapf::testing::sceneGroundTruth(kSample);
  const SampleMap m = mapExactBoxes();
  ASSERT_FALSE(m.in_view.empty());
  std::vector<bool> used(m.fused.size(), false);
  std::vector<double> errors;
  double tree_top_low_max = 0.0, building_error = -1.0;  // the figures README.md quotes
  for (const std::string& id : m.in_view) {
    const gapf::Obstacle& t = truth.at(id);
    const Eigen::Vector2d t_foot = t.p_W.head<2>();
    double best = 1e9;
    int best_i = -1;
    for (std::size_t i = 0; i < m.fused.size(); ++i) {
      if (used[i] || m.fused[i].obstacle.cls != t.cls) continue;
      const double d = (m.fused[i].obstacle.p_W.head<2>() - t_foot).norm();
      if (d < best) {
        best = d;
        best_i = static_cast<int>(i);
      }
    }
    SCOPED_TRACE(id);
    ASSERT_GE(best_i, 0) << "not mapped";
    used[static_cast<std::size_t>(best_i)] = true;
    const Eigen::Vector2d foot = m.fused[static_cast<std::size_t>(best_i)].obstacle.p_W.head<2>();
    const double top = m.fused[static_cast<std::size_t>(best_i)].obstacle.bounds().max.z();
    std::printf("[ figures  ] %s (%s): mapped %.2f m from the truth, top %.2f m (true %.2f m)\n", id.c_str(),
                std::string(toString(t.cls)).c_str(), best, top, t.bounds().max.z());
    if (t.cls == ObstacleClass::Building) {
      // Within the true footprint (a partial view cannot give the centre).
      EXPECT_LE(std::abs(foot.x() - t_foot.x()), t.half_extents.x());
      EXPECT_LE(std::abs(foot.y() - t_foot.y()), t.half_extents.y());
      building_error = best;
    } else {
      EXPECT_LE(best, t.cls == ObstacleClass::Tree ? 1.5 : 0.5);  // a crown's trunk is often hidden
      errors.push_back(best);
      if (t.cls == ObstacleClass::Tree) tree_top_low_max = std::max(tree_top_low_max, t.bounds().max.z() - top);
    }
  }
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  std::printf("[ figures  ] exact boxes: %zu objects in view, %zu fused, median error %.2f m (buildings aside)\n",
              m.in_view.size(), m.fused.size(), errors[errors.size() / 2]);
  EXPECT_LE(errors[errors.size() / 2], 0.5);
  // README.md ("Uncertainty instead of a flat map margin") and mapping/README.md ("Check in CI")
  // quote these figures of this test.
  using gapf::testing::quotedFigure;
  EXPECT_TRUE(quotedFigure(errors.front(), 0.02, 0.005, "README.md, mapping/README.md: the nearest foot [m]"));
  EXPECT_TRUE(quotedFigure(errors.back(), 1.29, 0.01, "README.md (1.3), mapping/README.md: the farthest foot [m]"));
  EXPECT_TRUE(quotedFigure(errors[errors.size() / 2], 0.17, 0.005, "mapping/README.md: the median foot error [m]"));
  EXPECT_TRUE(quotedFigure(tree_top_low_max, 1.6, 0.05, "README.md, mapping/README.md: the lowest tree top, below the truth [m]"));
  EXPECT_TRUE(quotedFigure(building_error, 1.85, 0.005, "mapping/README.md: B4 from its centre [m]"));
  EXPECT_EQ(m.in_view.size(), 13u) << "mapping/README.md: 13 objects in view";
  EXPECT_EQ(m.fused.size(), 13u) << "mapping/README.md: 13 fused obstacles";
}
