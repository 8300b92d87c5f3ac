// The rendered survey's truth checks (`gapf-render dji-survey`, a 100 m lawnmower at 75 % / 65 %
// overlap, two worlds), mapped from the renderer's exact boxes through the photos' own metadata:
// every gable building's height (to the ridge) within 15 % of the truth, every flat one within
// 15 % or its roof units' 1.6 m (which its outline does not show), every obstacle seen whole
// within 2 m horizontally, and the MakerNotes-only copy gives the same map. The detector's own
// errors are test_photo_survey's (slow) part. Figures: mapping/README.md "Heights from parallax".
#include "rendered_survey.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

class SurveyTruth : public gapf::testing::TempDirTest {
 protected:
  SurveyTruth() : TempDirTest("gapf-survey-truth-") {}
};

// Ids of the objects some photo shows whole (no box edge on the image border) with a box of at
// least `min_px` on its longer side.
std::set<std::string> seenWhole(const fs::path& dir, int width, int height, double min_px) {
  std::set<std::string> ids;
  std::ifstream in(dir / "truth" / "boxes.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    for (const auto& b : j["boxes"]) {
      const double x1 = b["box"][0], y1 = b["box"][1], x2 = b["box"][2], y2 = b["box"][3];
      if (x1 > 1 && y1 > 1 && x2 < width - 1 && y2 < height - 1 && std::max(x2 - x1, y2 - y1) >= min_px)
        ids.insert(b["id"].get<std::string>());
    }
  }
  return ids;
}

}  // namespace

TEST_F(SurveyTruth, BuildingHeightsWithinFifteenPercentAndObstaclesWithinTwoMetres) {
  for (const int seed : {1, 3}) {
    const fs::path dir = dir_ / ("seed" + std::to_string(seed));
    ASSERT_EQ(gapf::testing::renderSurvey("--out " + dir.string() + " --area 120 --seed " + std::to_string(seed)), 0);
    const auto fused = gapf::testing::mapFromTruthBoxes(dir, dir / "photos", nullptr);
    const auto notes = gapf::testing::mapFromTruthBoxes(dir, dir / "photos-makernotes", nullptr);
    const auto world = gapf::testing::surveyWorld(dir);
    const auto seen = seenWhole(dir, 800, 600, 8.0);
    std::map<std::string, gapf::scene::Building> buildings;
    for (const auto& b : world.buildings) buildings[b.id] = b;
    int checked = 0;
    for (const auto& t : gapf::scene::toObstacles(world)) {
      if (!seen.count(t.id)) continue;
      const auto m = gapf::testing::nearestFused(t, fused);
      ASSERT_TRUE(m.fused) << t.id;
      ++checked;
      EXPECT_LE(m.horizontal_m, 2.0) << "seed " << seed << " " << t.id;
      if (t.cls != gapf::ObstacleClass::Building) continue;
      const auto& b = buildings.at(t.id);
      const double h = m.fused->obstacle.bounds().max.z() - m.fused->obstacle.bounds().min.z();
      std::printf("figures: seed %d %s %s %.1f x %.1f m, %.1f m high: mapped %.1f m (%+.0f %%, %s), %.2f m away, %.1f x %.1f m\n", seed,
                  b.id.c_str(), b.roof == gapf::scene::RoofStyle::Gable ? "gable" : "flat", b.size_x, b.size_y, b.height, h,
                  100.0 * (h / b.height - 1.0), m.fused->height_source.c_str(), m.horizontal_m, 2 * m.fused->obstacle.half_extents.x(),
                  2 * m.fused->obstacle.half_extents.y());
      // A flat roof carries roof units up to 1.6 m high (the renderer's), inside its outline: no
      // box edge shows them, so the map measures the roof. A gable's ridge is measured.
      EXPECT_LE(h, 1.15 * b.height) << "seed " << seed << " " << b.id;
      if (b.roof == gapf::scene::RoofStyle::Gable) EXPECT_GE(h, 0.85 * b.height) << "seed " << seed << " " << b.id;
      else EXPECT_GE(h, std::min(0.85 * b.height, b.height - 1.6)) << "seed " << seed << " " << b.id;
    }
    EXPECT_GE(checked, 20) << "seed " << seed;
    // The MakerNotes-only copy: the same map.
    ASSERT_EQ(notes.size(), fused.size());
    for (std::size_t i = 0; i < fused.size(); ++i) {
      EXPECT_EQ(notes[i].obstacle.cls, fused[i].obstacle.cls);
      EXPECT_LT((notes[i].obstacle.p_W - fused[i].obstacle.p_W).norm(), 0.01) << fused[i].obstacle.id;
      EXPECT_NEAR(notes[i].obstacle.bounds().max.z(), fused[i].obstacle.bounds().max.z(), 0.01) << fused[i].obstacle.id;
    }
  }
}
