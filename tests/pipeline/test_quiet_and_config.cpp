// gapf run --quiet prints nothing but errors (no info logs, no OctoMap " done."), and
// --config F loads a mapping configuration (unknown keys are errors; given options win).
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using gapf::testing::CliResult;
using gapf::testing::runGapf;
using gapf::testing::runGapfRedirected;
using gapf::testing::slurp;

namespace {

const fs::path kSource = GAPF_SOURCE_DIR;

fs::path scratch(const std::string& name) { return gapf::testing::scratchFolder("gapf_quiet_config_", name); }

std::string runArgs(const fs::path& out) {
  return "run --input " + (kSource / "data/sample/flight-01").string() + " --model " + (kSource / "models/gapf-yolov8n.onnx").string() +
         " --mission " + (kSource / "data/sample/mission.json").string() + " --out " + out.string() +
         " --frame-step 15 --allow-unobserved --no-timings";
}

TEST(Quiet, RunPrintsNothingAndConfigIsApplied) {
  const fs::path d = scratch("quiet");
  // A configuration: the pose noise and the map's voxel size; --heading-sigma given wins.
  std::ofstream(d / "mapping.json") << R"({"fusion": {"gps_sigma_m": 2.5, "heading_sigma_deg": 9}, "octomap": {"resolution_m": 0.5}})";
  const int code = runGapfRedirected(runArgs(d / "out") + " --quiet --config " + (d / "mapping.json").string() + " --heading-sigma 1.5",
                            d / "stdout.txt", d / "stderr.txt");
  ASSERT_EQ(code, 0) << slurp(d / "stderr.txt");
  EXPECT_EQ(slurp(d / "stdout.txt"), "");
  // Warnings would be allowed; this run has none, and no info line nor OctoMap's " done.".
  const std::string err = slurp(d / "stderr.txt");
  EXPECT_EQ(err.find("[info]"), std::string::npos) << err;
  EXPECT_EQ(err.find("done."), std::string::npos) << err;
  const auto doc = nlohmann::json::parse(slurp(d / "out/flight-01/path.json"));
  EXPECT_DOUBLE_EQ(doc["uncertainty"]["gps_sigma_m"].get<double>(), 2.5);        // from the file
  EXPECT_DOUBLE_EQ(doc["uncertainty"]["heading_sigma_deg"].get<double>(), 1.5);  // the option wins
  // Without --quiet the same run reports (info logs and the summary).
  const int loud = runGapfRedirected(runArgs(d / "out2"), d / "stdout2.txt", d / "stderr2.txt");
  ASSERT_EQ(loud, 0);
  EXPECT_NE(slurp(d / "stdout2.txt").find("outputs:"), std::string::npos);
  EXPECT_NE(slurp(d / "stderr2.txt").find("[info]"), std::string::npos);
}

TEST(Config, UnknownKeysAndBadValuesAreErrors) {
  const fs::path d = scratch("config");
  std::ofstream(d / "typo.json") << R"({"fusion": {"gps_sigma": 2}})";
  CliResult r = runGapf(runArgs(d / "out") + " --config " + (d / "typo.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("typo.json: fusion.gps_sigma: is not a known field"), std::string::npos) << r.output;
  std::ofstream(d / "srt.json") << R"({"srt": {"altitude_m": -3}})";
  r = runGapf(runArgs(d / "out") + " --config " + (d / "srt.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("altitude_m"), std::string::npos) << r.output;
  r = runGapf(runArgs(d / "out") + " --config " + (d / "missing.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

}  // namespace
