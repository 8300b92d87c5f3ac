// Paths that must not leave gapf as missions: a status other than exact (refused, exit 2 naming
// it, unless --allow-partial, which marks the mission partial), a waypoint below the ground or
// outside the planning volume (always refused).
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using gapf::testing::CliResult;
using gapf::testing::runGapf;
using gapf::testing::slurp;
using nlohmann::json;

namespace {

const std::string kScenario = (fs::path(GAPF_SOURCE_DIR) / "data/scenarios/paper-simple.json").string();
const std::string kHome = " --home 47.397742,8.545594,488";

class ExportRefusals : public gapf::testing::TempDirTest {
 protected:
  ExportRefusals() : TempDirTest("gapf_export_refusals_") {}
  json plan(const std::string& extra) {
    const CliResult r = runGapf("plan --scenario " + kScenario + " --no-timings " + extra + " --out " + (dir_ / "p.json").string());
    EXPECT_LE(r.exit_code, 1) << r.output;
    return json::parse(slurp(dir_ / "p.json"));
  }
  std::string save(const json& j, const std::string& name) {
    std::ofstream(dir_ / name) << j.dump();
    return (dir_ / name).string();
  }
  CliResult exportAs(const std::string& path, const std::string& format, const std::string& extra = "") {
    return runGapf("export --path " + path + " --format " + format + kHome + extra + " --out " + (dir_ / ("m." + format)).string());
  }
};

TEST_F(ExportRefusals, APartialPathIsRefusedInEveryMissionFormat) {
  const json doc = plan("--time-limit 1e-9");
  ASSERT_NE(doc["status"], "exact");
  const std::string path = save(doc, "partial.json");
  for (const std::string f : {"plan", "wpl", "geojson", "kml", "csv"}) {
    const CliResult r = exportAs(path, f);
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << r.output;
    EXPECT_NE(r.output.find("status is '" + doc["status"].get<std::string>() + "'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--allow-partial"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / ("m." + f))) << f;
  }
}

TEST_F(ExportRefusals, EveryNonExactStatusIsNamed) {
  json doc = plan("");
  ASSERT_EQ(doc["status"], "exact");
  for (const std::string status : {"too_few_frames", "unobserved", "local_minimum"}) {
    doc["status"] = status;
    const CliResult r = exportAs(save(doc, status + ".json"), "plan");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("'" + status + "'"), std::string::npos) << r.output;
  }
}

TEST_F(ExportRefusals, AllowPartialMarksTheMissionPartial) {
  const json doc = plan("--time-limit 1e-9");
  const std::string status = doc["status"];
  const std::string path = save(doc, "partial.json");
  ASSERT_EQ(exportAs(path, "plan", " --allow-partial").exit_code, 0);
  const json plan_file = json::parse(slurp(dir_ / "m.plan"));
  EXPECT_EQ(plan_file["gapf"]["partial"], true);
  EXPECT_EQ(plan_file["gapf"]["status"], status);
  ASSERT_EQ(exportAs(path, "geojson", " --allow-partial").exit_code, 0);
  const json gj = json::parse(slurp(dir_ / "m.geojson"));
  EXPECT_EQ(gj["features"][0]["properties"]["partial"], true);
  ASSERT_EQ(exportAs(path, "kml", " --allow-partial").exit_code, 0);
  EXPECT_NE(slurp(dir_ / "m.kml").find("PARTIAL"), std::string::npos);
  EXPECT_NE(slurp(dir_ / "m.kml").find("<Data name=\"partial\"><value>true</value>"), std::string::npos);
  // An exact path carries no mark.
  ASSERT_EQ(exportAs(save(plan(""), "exact.json"), "plan").exit_code, 0);
  EXPECT_FALSE(json::parse(slurp(dir_ / "m.plan")).contains("gapf"));
}

TEST_F(ExportRefusals, AWaypointBelowTheGroundIsRefusedEvenWhenPartialIsAllowed) {
  json doc = plan("");
  doc["waypoints"][1]["enu"][2] = -1000000.0;
  const std::string path = save(doc, "deep.json");
  for (const std::string extra : {"", " --allow-partial"}) {
    const CliResult r = exportAs(path, "wpl", extra);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("waypoints[1].enu"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("below the ground"), std::string::npos) << r.output;
  }
  doc.erase("bounds");  // without a recorded volume, the ground is z = 0
  const CliResult r = exportAs(save(doc, "deep-nobounds.json"), "wpl");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST_F(ExportRefusals, AWaypointOutsideThePlanningVolumeIsRefused) {
  json doc = plan("");
  ASSERT_TRUE(doc.contains("bounds"));  // gapf plan records the volume
  doc["waypoints"][1]["enu"][0] = 500.0;
  const CliResult r = exportAs(save(doc, "far.json"), "plan");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("outside the planning volume"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m.plan"));
}

}  // namespace
