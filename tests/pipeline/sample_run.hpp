#pragma once
// Shared by the `gapf run` tests on rendered flights: the bundled sample's paths, cutting a small
// sequence out of it, and scoring a run's output against a sequence's ground truth (recall of the
// objects in view, foot error of the matched ones, the path's clearance from the true world by the
// independent checker).
#include "independent_checker.hpp"
#include "scene_truth.hpp"
#include "temp_dir_test.hpp"
#include "test_model.hpp"

#include "gapf/common/obstacle.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>
#include <unistd.h>

namespace gapf::testing {

inline const std::filesystem::path kSample = std::filesystem::path(GAPF_SOURCE_DIR) / "data/sample/flight-01";
inline const std::filesystem::path kMission = std::filesystem::path(GAPF_SOURCE_DIR) / "data/sample/mission.json";
// The bundled model (GAPF_TEST_MODEL may point elsewhere while developing a new model).
inline const std::filesystem::path kModel = testModelPath();

inline nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return nlohmann::json::parse(in);
}

// A fresh folder per test (TempDirTest) for tests that run the bundled model (which must be there:
// it is part of the repository).
class SampleRunTest : public TempDirTest {
 protected:
  explicit SampleRunTest(std::string prefix) : TempDirTest(std::move(prefix)) {}
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(kModel)) << "the bundled model " << kModel << " is missing";
    TempDirTest::SetUp();
  }
};

// Frames [first, first + n_frames) of the sample as the sequence `seq`, with the poses of only the
// first n_poses of them (all when negative).
inline std::filesystem::path cutSample(const std::filesystem::path& seq, int first, int n_frames, int n_poses = -1) {
  namespace fs = std::filesystem;
  if (n_poses < 0) n_poses = n_frames;
  fs::create_directories(seq / "frames");
  fs::copy_file(kSample / "camera.json", seq / "camera.json");
  std::ifstream poses(kSample / "poses.jsonl");
  std::ofstream out(seq / "poses.jsonl");
  std::string line;
  for (int i = 0; std::getline(poses, line); ++i) {
    if (i < first || i >= first + n_frames) continue;
    if (i < first + n_poses) out << line << "\n";
    const std::string frame = nlohmann::json::parse(line).at("frame");
    fs::copy_file(kSample / "frames" / frame, seq / "frames" / frame);
  }
  return seq;
}

// Ids of the ground-truth objects with a box in at least one frame: the ones in the camera's view.
inline std::set<std::string> objectsInView(const std::filesystem::path& seq) {
  std::set<std::string> ids;
  std::ifstream in(seq / "gt_boxes.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json frame = nlohmann::json::parse(line);  // named: a range-for over a temporary's member dangles
    for (const auto& b : frame.at("boxes")) ids.insert(b.at("id").get<std::string>());
  }
  return ids;
}

inline Vec3 vec3Of(const nlohmann::json& a) { return Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()); }

// The foot of a mapped obstacle (obstacles.json or path.json "obstacles": sphere and box "center",
// column "base").
inline Eigen::Vector2d footprint(const nlohmann::json& o) {
  return vec3Of(o.contains("center") ? o["center"] : o["base"]).head<2>();
}

struct RecallScore {
  std::size_t in_view = 0;
  int found = 0;
  double recall = 0.0;
  std::vector<double> errors_m;      // foot errors of the matched objects, sorted
  double median_error_m = 1e9;       // 1e9 when nothing matched
  std::vector<std::string> missed;   // ids in view that matched nothing
};

// Each object in view, in id order, takes the nearest unused mapped obstacle of its class; it is
// found when that one's foot lies within max(min_gate_m, the object's own size) of the truth.
inline RecallScore scoreRecall(const std::map<std::string, gapf::Obstacle>& truth, const std::set<std::string>& in_view,
                               const nlohmann::json& fused, double min_gate_m) {
  RecallScore s;
  s.in_view = in_view.size();
  std::vector<bool> used(fused.size(), false);
  for (const std::string& id : in_view) {
    const gapf::Obstacle& gt = truth.at(id);
    double best = 1e9;
    int best_i = -1;
    for (std::size_t i = 0; i < fused.size(); ++i) {
      if (used[i] || fused[i]["class"] != std::string(toString(gt.cls))) continue;
      const double d = (footprint(fused[i]) - gt.p_W.head<2>()).norm();
      if (d < best) {
        best = d;
        best_i = static_cast<int>(i);
      }
    }
    const double gate = std::max(min_gate_m, gt.shape == gapf::Shape::Box ? gt.half_extents.head<2>().norm() : gt.radius);
    if (best_i >= 0 && best <= gate) {
      used[static_cast<std::size_t>(best_i)] = true;
      ++s.found;
      s.errors_m.push_back(best);
    } else {
      s.missed.push_back(id);
    }
  }
  std::sort(s.errors_m.begin(), s.errors_m.end());
  s.recall = in_view.empty() ? 0.0 : double(s.found) / double(in_view.size());
  if (!s.errors_m.empty()) s.median_error_m = s.errors_m[s.errors_m.size() / 2];
  return s;
}

// path.json's waypoints (as planning waypoints; the stage does not matter to the checker) and box.
inline std::vector<planning::Waypoint> waypointsOf(const nlohmann::json& path) {
  std::vector<planning::Waypoint> out;
  for (const auto& w : path["waypoints"]) out.push_back({vec3Of(w["enu"]), planning::Stage::Iapf});
  return out;
}
inline gapf::Aabb boundsOf(const nlohmann::json& path) {
  return {vec3Of(path["bounds"]["min"]), vec3Of(path["bounds"]["max"])};
}

// path.json's path against the true world, with its own safety radius.
inline PathCheck checkAgainstTruth(const std::map<std::string, gapf::Obstacle>& truth, const nlohmann::json& path,
                                   double spacing = 0.01) {
  std::vector<gapf::Obstacle> world;
  for (const auto& [id, o] : truth) world.push_back(o);
  return checkPath(world, boundsOf(path), waypointsOf(path), path["safety_radius_m"].get<double>(), spacing);
}

}  // namespace gapf::testing
