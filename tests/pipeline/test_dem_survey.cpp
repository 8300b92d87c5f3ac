// The rendered survey over sloped ground (`gapf-render dji-survey --slope`, which writes its DEM as
// a UTM GeoTIFF): mapped over the DEM (DemTerrain, read with GDAL and transformed from WGS84 with
// OGR), the obstacles' tops come within 1 m of the truth; over the flat take-off ground they do
// not. `gapf run --dem` records the DEM in path.json, and without it path.json says the ground was
// taken as flat; a DEM that does not cover the flight exits 2 naming the file.
// Small: 12 photos of 400 x 300 (mapping mapping/README.md "Terrain" quotes the figures).
#include "gapf_cli.hpp"
#include "rendered_survey.hpp"
#include "temp_dir_test.hpp"

#include "gapf/common/input_error.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;
using gapf::testing::runGapf;
using gapf::testing::slurp;

namespace {

class DemSurvey : public gapf::testing::TempDirTest {
 protected:
  DemSurvey() : TempDirTest("gapf-dem-survey-") {}
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_EQ(gapf::testing::renderSurvey("--out " + dir_.string() + " --area 60 --seed 3 --slope 12 --width 400 --height 300"), 0);
    ASSERT_TRUE(fs::exists(dir_ / "dem.tif"));
  }
};

// The objects seen with a box at least 8 px on its longer side in some photo: smaller ones (a
// sign's 1.2 m plate is 4 px from 100 m at this size) are lifted from whole-pixel boxes whose
// quantisation alone moves their top by a metre, slope or not.
std::set<std::string> seenIds(const fs::path& dir) {
  std::map<std::string, double> side;
  std::ifstream in(dir / "truth" / "boxes.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    for (const auto& b : j["boxes"]) {
      const double s = std::max(b["box"][2].get<double>() - b["box"][0].get<double>(), b["box"][3].get<double>() - b["box"][1].get<double>());
      double& best = side[b["id"].get<std::string>()];
      best = std::max(best, s);
    }
  }
  std::set<std::string> ids;
  for (const auto& [id, s] : side)
    if (s >= 8.0) ids.insert(id);
  return ids;
}

// Per seen object (by truth id): the top of its fused obstacle (same class, within 2 m
// horizontally) minus its true top.
std::map<std::string, double> topErrors(const fs::path& dir, const std::vector<gapf::mapping::FusedObstacle>& fused, const char* label) {
  const auto world = gapf::testing::surveyWorld(dir);
  const auto seen = seenIds(dir);
  std::map<std::string, double> out;
  for (const auto& t : gapf::scene::toObstacles(world)) {
    if (!seen.count(t.id)) continue;
    const auto m = gapf::testing::nearestFused(t, fused);
    if (!m.fused || m.horizontal_m > 2.0) continue;
    const double err = m.fused->obstacle.bounds().max.z() - t.bounds().max.z();
    std::printf("figures: %-10s %-3s %-8s ground %+5.1f m, top %6.2f m for %6.2f (%+5.2f), %.2f m away\n", label, t.id.c_str(),
                std::string(gapf::toString(t.cls)).c_str(), world.groundHeight(t.p_W.x(), t.p_W.y()), m.fused->obstacle.bounds().max.z(),
                t.bounds().max.z(), err, m.horizontal_m);
    out[t.id] = err;
  }
  return out;
}

}  // namespace

// The same world (seed) rendered over flat ground is the reference: the terrain is what differs.
// Over its DEM, no object's top on the slope is more than 1 m further off than in the flat world
// (the rest is lifting's own error, on flat ground too: tree tops read up to 1.7 m low); taking
// the slope as flat adds more.
TEST_F(DemSurvey, ObstaclesOnTheSlopeComeWithinAMetreOverTheDemAndNotOverFlatGround) {
  // At 800 x 600 (the survey's default size): at 400 x 300 a 28 m roof's outline moves by a pixel
  // between the two worlds, a metre of height from 100 m.
  const fs::path slope = dir_ / "slope", flat_world = dir_ / "flat-world";
  ASSERT_EQ(gapf::testing::renderSurvey("--out " + slope.string() + " --area 60 --seed 3 --slope 12"), 0);
  ASSERT_EQ(gapf::testing::renderSurvey("--out " + flat_world.string() + " --area 60 --seed 3"), 0);
  const auto geo = gapf::testing::surveyGeo(slope);
  const auto dem = std::make_shared<gapf::mapping::DemTerrain>(slope / "dem.tif", geo, Eigen::AlignedBox2d(Eigen::Vector2d(-80, -80), Eigen::Vector2d(80, 80)));
  EXPECT_NE(dem->info().crs.find("UTM"), std::string::npos) << dem->info().crs;  // another CRS than the photos' WGS84
  const auto over_dem = topErrors(slope, gapf::testing::mapFromTruthBoxes(slope, slope / "photos", dem), "slope+DEM");
  const auto as_flat = topErrors(slope, gapf::testing::mapFromTruthBoxes(slope, slope / "photos", nullptr), "slope-flat");
  const auto reference = topErrors(flat_world, gapf::testing::mapFromTruthBoxes(flat_world, flat_world / "photos", nullptr), "flat-world");
  int compared = 0;
  double worst_dem = 0.0, worst_flat = 0.0, sum_dem = 0.0, sum_flat = 0.0;
  for (const auto& [id, ref] : reference) {
    if (!over_dem.count(id) || !as_flat.count(id)) continue;
    ++compared;
    // What the slope adds to the object's error over flat ground (lifting's own error, e.g. a
    // tree top 1.3 m high in one world and right in the other, is not the terrain's).
    const double d = std::max(0.0, std::abs(over_dem.at(id)) - std::abs(ref)), f = std::max(0.0, std::abs(as_flat.at(id)) - std::abs(ref));
    EXPECT_LE(d, 1.0) << id << ": top error " << over_dem.at(id) << " m over the DEM, " << ref << " m over flat ground";
    worst_dem = std::max(worst_dem, d), worst_flat = std::max(worst_flat, f);
    sum_dem += d, sum_flat += f;
  }
  std::printf("figures: %d objects: error added to the flat world's, over the DEM mean %.2f m, worst %.2f m; taken as flat mean %.2f m, worst %.2f m\n",
              compared, sum_dem / std::max(1, compared), worst_dem, sum_flat / std::max(1, compared), worst_flat);
  EXPECT_GE(compared, 20);
  EXPECT_GT(worst_flat, 2.0);  // the slope is large enough that flat ground is wrong
  EXPECT_LT(sum_dem, 0.5 * sum_flat);
}

TEST_F(DemSurvey, GapfRunRecordsTheDemOrSaysTheGroundWasTakenAsFlat) {
  const std::string common = " --home 47.397742,8.545594,488 --start 0,-30,45 --goal 0,30,45 --quiet --no-timings --out ";
  auto r = runGapf("run --input " + (dir_ / "photos").string() + " --dem " + (dir_ / "dem.tif").string() + common + (dir_ / "dem").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json a = json::parse(slurp(dir_ / "dem" / "photos" / "path.json"));
  EXPECT_EQ(a["terrain"]["model"], "dem");
  EXPECT_NE(a["terrain"]["crs"].get<std::string>().find("UTM"), std::string::npos);
  EXPECT_LT(a["bounds"]["min"][2].get<double>(), -1.0);  // the floor follows the DEM down the slope
  EXPECT_GT(a["terrain"]["path_clearance_min_m"].get<double>(), 0.0);

  r = runGapf("run --input " + (dir_ / "photos").string() + common + (dir_ / "flat").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json b = json::parse(slurp(dir_ / "flat" / "photos" / "path.json"));
  EXPECT_EQ(b["terrain"]["model"], "flat");
  EXPECT_NE(b["terrain"]["assumed"].get<std::string>().find("taken as flat"), std::string::npos);
  EXPECT_EQ(b["bounds"]["min"][2].get<double>(), 0.0);
}

TEST_F(DemSurvey, ADemThatDoesNotCoverTheFlightExitsTwoNamingIt) {
  // The same DEM placed 5 km away: its home point (the take-off) is not over it.
  const std::string common = " --start 0,-30,45 --goal 0,30,45 --quiet --out " + (dir_ / "out").string();
  auto r = runGapf("run --input " + (dir_ / "photos").string() + " --dem " + (dir_ / "dem.tif").string() +
                   " --home 47.44,8.545594,488" + common);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("dem.tif"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "photos" / "path.json"));
  // Not a raster at all.
  std::ofstream(dir_ / "junk.tif") << "not a GeoTIFF";
  r = runGapf("run --input " + (dir_ / "photos").string() + " --dem " + (dir_ / "junk.tif").string() + " --home 47.397742,8.545594,488" + common);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("junk.tif"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "photos" / "path.json"));
}
