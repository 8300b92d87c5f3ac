// A rendered lawnmower survey written as DJI stills (`gapf-render dji-survey`): `gapf run` on the
// XMP photos (every other line with the gimbal-lock pair yaw = heading + 100, roll = -100) and on
// the MakerNotes-only copy (plain yaw, sea-level altitudes, so with --home's ground altitude) gives
// the same map; the cameras are where the truth put them; the path keeps the safety radius from
// the true world; every true building maps as one obstacle near its centre. Prints the
// buildings' mapped heights against the truth (mapping/README.md "Heights from parallax" quotes them).
#include "gapf_cli.hpp"
#include "sample_run.hpp"
#include "temp_dir_test.hpp"

#include "gapf/common/obstacle.hpp"
#include "gapf/scene/world.hpp"
#include "gapf/scene/world_json.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;
using gapf::testing::kModel;
using gapf::testing::runGapf;
using gapf::testing::slurp;

namespace {

class PhotoSurvey : public gapf::testing::TempDirTest {
 protected:
  PhotoSurvey() : TempDirTest("gapf-photo-survey-") {}
};

gapf::testing::CliResult render(const std::string& args) {
  const std::string cmd = std::string(GAPF_BINARY_DIR) + "/tools/scene/gapf-render " + args + " 2>&1";
  gapf::testing::CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) r.output += buf;
  r.exit_code = p ? WEXITSTATUS(pclose(p)) : -1;
  return r;
}

std::array<double, 2> horizontalCentre(const json& o) {
  const json& c = o.contains("center") ? o["center"] : o["base"];
  return {c[0].get<double>(), c[1].get<double>()};
}

}  // namespace

TEST_F(PhotoSurvey, MakerNotesOnlyCopyGivesTheSameMapAsTheXmpPhotos) {
  ASSERT_TRUE(fs::exists(kModel));
  auto r = render("dji-survey --out " + dir_.string() + " --area 120 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json survey = json::parse(slurp(dir_ / "truth" / "survey.json"));
  const std::string home = std::to_string(survey["home"]["lat"].get<double>()) + "," + std::to_string(survey["home"]["lon"].get<double>()) +
                           "," + std::to_string(survey["home"]["alt"].get<double>());
  // At 15 m, below several buildings' tops (up to 22.8 m in this world), so that the path
  // has to keep clear of them.
  const std::string common = " --model " + kModel.string() + " --home " + home + " --start 0,-40,15 --goal 0,40,15 --quiet --no-timings";
  r = runGapf("run --input " + (dir_ / "photos").string() + " --out " + (dir_ / "out").string() + common);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  // Without --home's ground altitude the MakerNotes copy (no RelativeAltitude) is refused.
  auto refused = runGapf("run --input " + (dir_ / "photos-makernotes").string() + " --out " + (dir_ / "out").string() + " --model " +
                         kModel.string() + " --start 0,-40,15 --goal 0,40,15 --quiet");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--home LAT,LON,GROUND_ALT"), std::string::npos) << refused.output;
  r = runGapf("run --input " + (dir_ / "photos-makernotes").string() + " --out " + (dir_ / "out").string() + common);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;

  const json a = json::parse(slurp(dir_ / "out" / "photos" / "path.json"));
  const json b = json::parse(slurp(dir_ / "out" / "photos-makernotes" / "path.json"));
  EXPECT_EQ(a["telemetry"]["angle_sources"]["heading"]["XMP gimbal"], a["sequence"]["frames_used"]);
  EXPECT_EQ(b["telemetry"]["angle_sources"]["heading"]["MakerNotes camera"], b["sequence"]["frames_used"]);
  EXPECT_EQ(a["sequence"]["frames_used"], b["sequence"]["frames_used"]);
  EXPECT_EQ(a["status"], b["status"]);
  ASSERT_EQ(a["obstacles"].size(), b["obstacles"].size());
  ASSERT_GT(a["obstacles"].size(), 0u);
  double worst = 0.0;
  for (std::size_t i = 0; i < a["obstacles"].size(); ++i) {
    const json& oa = a["obstacles"][i];
    const json& ob = b["obstacles"][i];
    EXPECT_EQ(oa["class"], ob["class"]);
    const auto ca = horizontalCentre(oa), cb = horizontalCentre(ob);
    worst = std::max(worst, std::hypot(ca[0] - cb[0], ca[1] - cb[1]));
  }
  EXPECT_LT(worst, 0.01) << "largest horizontal difference between the two maps";

  // The cameras: where the truth put them (W's origin is the take-off point given as --home).
  std::stringstream poses(slurp(dir_ / "truth" / "poses.jsonl"));
  std::string line;
  std::size_t k = 0;
  const json& track = a["telemetry"]["camera_track_enu"];
  while (std::getline(poses, line) && k < track.size()) {
    const json p = json::parse(line);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(track[k][c].get<double>(), p["enu"][c].get<double>(), 0.01) << p["frame"];
    ++k;
  }
  EXPECT_EQ(k, track.size());

  // The path keeps the safety radius from the true world (the renderer's objects as planning
  // primitives), sampled every 0.25 m.
  {
    const auto truth = gapf::scene::toObstacles(gapf::scene::loadWorld(dir_ / "truth" / "world.json"));
    const json& wps = a["waypoints"];
    ASSERT_GE(wps.size(), 2u);
    double least = 1e9;
    for (std::size_t i = 0; i + 1 < wps.size(); ++i) {
      const gapf::Vec3 p0(wps[i]["enu"][0].get<double>(), wps[i]["enu"][1].get<double>(), wps[i]["enu"][2].get<double>());
      const gapf::Vec3 p1(wps[i + 1]["enu"][0].get<double>(), wps[i + 1]["enu"][1].get<double>(), wps[i + 1]["enu"][2].get<double>());
      const int n = std::max(1, static_cast<int>(std::ceil((p1 - p0).norm() / 0.25)));
      for (int step = 0; step <= n; ++step)
        for (const auto& o : truth) least = std::min(least, gapf::surfaceDistance(o, p0 + (p1 - p0) * (double(step) / n)).distance);
    }
    std::printf("figures: path %.1f m (%s), %.2f m from the true world (safety radius %.2f m)\n", a["length_m"].get<double>(),
                a["status"].get<std::string>().c_str(), least, a["safety_radius_m"].get<double>());
    EXPECT_GE(least, a["safety_radius_m"].get<double>());
  }

  // The buildings against the truth: exactly one mapped building per true one (its centre on the
  // footprint or within 3 m of it), within 2 m of the true centre, its height from parallax; its
  // top within 15 % of the truth, or, on a flat roof, the roof itself with the roof units on it
  // (up to fusion.parallax.roof_units_m, 2 m, above the box) within the height interval. Every
  // true top lies inside its obstacle's height interval (mapping/README.md "Heights from parallax").
  const json world = json::parse(slurp(dir_ / "truth" / "world.json"));
  constexpr double kMarginM = 3.0;
  int within_15 = 0;
  for (const auto& t : world["buildings"]) {
    const double tx = t["centre"][0].get<double>(), ty = t["centre"][1].get<double>(), truth_h = t["height"].get<double>();
    std::vector<const json*> near;
    for (const auto& o : a["obstacles"]) {
      if (o["class"] != "building") continue;
      const auto c = horizontalCentre(o);
      if (std::abs(c[0] - tx) <= 0.5 * t["size_x"].get<double>() + kMarginM && std::abs(c[1] - ty) <= 0.5 * t["size_y"].get<double>() + kMarginM)
        near.push_back(&o);
    }
    const std::string id = t["id"].get<std::string>();
    std::printf("figures: %s: %zu mapped building(s) on its footprint (+%.0f m)\n", id.c_str(), near.size(), kMarginM);
    ASSERT_EQ(near.size(), 1u) << id << ": one true building, one mapped building";
    const json& o = *near.front();
    const auto c = horizontalCentre(o);
    const double d = std::hypot(c[0] - tx, c[1] - ty);
    const double h = o["center"][2].get<double>() + 0.5 * o["size"][2].get<double>();
    const double lower = o["uncertainty"]["top_bounds_z_m"][0].get<double>(), upper = o["uncertainty"]["top_bounds_z_m"][1].get<double>();
    std::printf("figures: %s %s %.1f m high: %s %.1f m (%+.0f %%, %s, interval %.1f to %.1f m), %.2f m away\n", id.c_str(),
                t["roof"].get<std::string>().c_str(), truth_h, o["id"].get<std::string>().c_str(), h, 100.0 * (h / truth_h - 1.0),
                o["height_source"].get<std::string>().c_str(), lower, upper, d);
    EXPECT_LE(d, 2.0) << id;
    EXPECT_EQ(o["height_source"], "parallax") << id;
    EXPECT_GE(truth_h, lower) << id;
    EXPECT_LE(truth_h, upper) << id;
    const bool within = std::abs(h - truth_h) <= 0.15 * truth_h;
    within_15 += within;
    if (!within) {
      // mapping/README.md: B3 (6.1 m, flat) maps at its roof, 4.0 m; the roof units, the
      // building's top, show in no box edge. The renderer's units stand at most 1.6 m (and 30 %
      // of the height) on the roof (tools/scene/src/render.cpp, addBuilding): the roof within 15 % of that lowest
      // roof, and the units inside the interval (asserted above).
      EXPECT_EQ(t["roof"], "flat") << id << ": a gable's top is its ridge, which the boxes show";
      const double lowest_roof = truth_h - std::min(1.6, 0.3 * truth_h);
      EXPECT_GE(h, 0.85 * lowest_roof) << id << ": below the renderer's lowest roof";
      EXPECT_LT(h, truth_h) << id;
    }
  }
  // mapping/README.md: 6 of the 7 within 15 %. Re-measured with the model.
  std::printf("figures: %d of %zu buildings within 15 %%\n", within_15, world["buildings"].size());
  EXPECT_GE(within_15, 6);
}
