// Settings declared once (gapf/common/param_visitor.hpp) reach the command line: gapf run's options
// take their names, defaults, ranges and help from the declarations (pipeline/src/run_params.cpp,
// mapping/src/params.cpp), every out-of-range value in a --config file or on the command line
// exits 2 naming the key, and every command takes --quiet (and --no-timings where it writes
// seconds) with one help text.
#include "cli_params.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/detect/params.hpp"
#include "gapf/mapping/params.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"
#include "param_perturb.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using gapf::testing::CliResult;
using gapf::testing::runGapf;
using namespace gapf::pipeline;

namespace {

const fs::path kSource = GAPF_SOURCE_DIR;

fs::path scratch(const std::string& name) { return gapf::testing::scratchFolder("gapf_run_params_", name); }

// A run that would work (the sample, one frame in 15), so that only the option under test fails.
std::string runArgs(const fs::path& out) {
  return "run --input " + (kSource / "data/sample/flight-01").string() + " --mission " + (kSource / "data/sample/mission.json").string() +
         " --out " + out.string() + " --frame-step 15 --allow-unobserved --no-timings";
}

// README.md's gapf run settings table must be the generated one. On a mismatch, regenerate with
//   GAPF_WRITE_PARAM_TABLE=1 build/tests/pipeline/pipeline_test_run_params
TEST(RunParams, ReadmeTableIsTheGeneratedOne) {
  const std::string generated = runSettingsMarkdown();
  const std::string current = gapf::readmeSection((kSource / "README.md").string(), "<!-- run-settings:begin -->\n",
                                                  "<!-- run-settings:end -->", generated);
  EXPECT_EQ(current, generated) << "README.md's gapf run settings table is stale; regenerate it with\n"
                                   "  GAPF_WRITE_PARAM_TABLE=1 build/tests/pipeline/pipeline_test_run_params";
}

TEST(RunParams, OptionNamesComeFromTheKeys) {
  EXPECT_EQ(optionNameOf("safety_radius"), "--safety-radius");
  EXPECT_EQ(optionNameOf("gps_sigma_m"), "--gps-sigma");
  EXPECT_EQ(optionNameOf("heading_sigma_deg"), "--heading-sigma");
  EXPECT_EQ(optionNameOf("time_limit_s"), "--time-limit");
  EXPECT_EQ(optionNameOf("fusion.parallax.min_views"), "--min-views");
  EXPECT_EQ(optionNameOf("size_px"), "--size");
}

// A flag that is on by default becomes --no-<name>, which turns it off; not given, the value
// stays. gapf plot's size comes from its declaration, in the library and on the command line.
TEST(RunParams, FlagsOnByDefaultGetANoFormAndPlotSizeIsDeclaredOnce) {
  for (const bool given : {false, true}) {
    CLI::App app;
    DeclaredOptions plot;
    plot.add(app, PlotConfig{}, {"size_px", "tree", "threat"});
    std::vector<std::string> args = {"--size", "640"};
    if (given) args.push_back("--no-tree");
    std::reverse(args.begin(), args.end());
    app.parse(args);
    PlotConfig cfg;
    plot.apply(cfg);
    EXPECT_EQ(cfg.size_px, 640);
    EXPECT_EQ(cfg.draw_tree, !given);
    EXPECT_TRUE(cfg.draw_threat_zones);
  }
  PlotConfig tiny;
  tiny.size_px = 50;
  EXPECT_THROW(gapf::checkParams(tiny, "plot"), gapf::InputError);
  const CliResult r = runGapf("plot --path " + (kSource / "data/scenarios/paper-simple.json").string() + " --size 50");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--size"), std::string::npos) << r.output;
  const CliResult help = runGapf("export --help");
  EXPECT_NE(help.output.find("--no-thin"), std::string::npos) << help.output;
}

// Given options are written over the configuration; options not given leave it (so that a
// --config file's value stays).
TEST(RunParams, GivenOptionsWinAndOthersLeaveTheValue) {
  CLI::App app;
  DeclaredOptions run, noise;
  run.add(app, RunConfig{}, {"planner", "seed", "safety_radius", "frame_step", "k_sigma"});
  noise.add(app, gapf::mapping::PoseNoise{}, {"gps_sigma_m", "heading_sigma_deg"});
  std::vector<std::string> args = {"--heading-sigma", "1.5", "--frame-step", "4", "--planner", "irrt", "--seed", "7"};
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  app.parse(args);
  RunConfig cfg;
  cfg.safety_radius = 0.7;  // as a --config file would have set it
  gapf::mapping::PoseNoise pose;
  pose.gps_sigma_m = 2.5;
  run.apply(cfg);
  noise.apply(pose);
  EXPECT_EQ(cfg.planner, "irrt");
  EXPECT_EQ(cfg.seed, 7u);
  EXPECT_EQ(cfg.frame_step, 4);
  EXPECT_DOUBLE_EQ(cfg.safety_radius, 0.7);  // not given: the file's value
  EXPECT_DOUBLE_EQ(pose.gps_sigma_m, 2.5);
  EXPECT_DOUBLE_EQ(pose.heading_sigma_deg, 1.5);
  EXPECT_TRUE(noise.given("heading_sigma_deg"));
  EXPECT_FALSE(noise.given("gps_sigma_m"));
  // An undeclared key is a programming error, found when the options are made.
  CLI::App other;
  DeclaredOptions bad;
  EXPECT_THROW(bad.add(other, RunConfig{}, {"safety_radiuss"}), std::logic_error);
}

// The help shows each generated option with the declaration's default and range.
TEST(RunParams, HelpShowsTheDeclaredDefaultsAndRanges) {
  const CliResult r = runGapf("run --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const RunConfig d;
  const gapf::mapping::PoseNoise noise;
  for (const std::string& expected :
       {"--safety-radius NUMBER:in [0, 1000]=" + gapf::formatParamNumber(d.safety_radius),
        "--k-sigma NUMBER:in [0, 100]=" + gapf::formatParamNumber(d.inflation.k_sigma),
        "--gps-sigma NUMBER:in [0, 1000]=" + gapf::formatParamNumber(noise.gps_sigma_m),
        "--time-limit NUMBER:in (0, 86400]=" + gapf::formatParamNumber(d.stop.time_limit_s),
        "--frame-step INT:in [1, 1000000]=" + std::to_string(d.frame_step), std::string("--planner NAME:{"), "=" + d.planner,
        std::string("--altitude NUMBER:>= 0")})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
}

// Every out-of-range value exits 2 naming its key or option, before any output.
TEST(RunParams, OutOfRangeValuesExitTwoNamingTheKey) {
  const fs::path d = scratch("ranges");
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--planner astar", "--planner: astar not in"},  // was exit 3 "internal error"
      {"--safety-radius -1", "--safety-radius"},
      {"--safety-radius nan", "--safety-radius"},
      {"--map-margin -0.5", "--map-margin"},
      {"--k-sigma 101", "--k-sigma"},
      {"--gps-sigma -1", "--gps-sigma"},
      {"--heading-sigma 181", "--heading-sigma"},
      {"--time-limit 0", "--time-limit"},
      {"--frame-step 0", "--frame-step"},
      {"--seed -1", "--seed"},
      {"--altitude -2", "--altitude"},
  };
  for (const auto& [option, named] : options) {
    const CliResult r = runGapf(runArgs(d / "out") + " " + option);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << option << "\n" << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << option << "\n" << r.output;
  }
  const std::vector<std::pair<std::string, std::string>> files = {
      {R"({"fusion": {"outlier_mads": -5}})", "fusion.outlier_mads: must be > 0"},  // was exit 3
      {R"({"lift": {"tree_clear_height_m": -3}})", "lift.tree_clear_height_m: must be >= 0"},  // was accepted
      {R"({"fusion": {"eta": {"pole": 0}}})", "fusion.eta.pole: must be > 0"},
      {R"({"fusion": {"parallax": {"min_views": 1}}})", "fusion.parallax.min_views: must be >= 2"},
      {R"({"attitude": {"heading_deg": 400}})", "attitude.heading_deg: must be in [-360, 360]"},
      {R"({"octomap": {"resolution_m": 0.001}})", "octomap.resolution_m: must be in [0.01, 10]"},
  };
  int i = 0;
  for (const auto& [text, named] : files) {
    const fs::path file = d / ("c" + std::to_string(i++) + ".json");
    std::ofstream(file) << text;
    const CliResult r = runGapf(runArgs(d / "out") + " --config " + file.string());
    EXPECT_EQ(r.exit_code, 2) << text << "\n" << r.output;
    EXPECT_NE(r.output.find(file.string() + ": " + named), std::string::npos) << text << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "out"));
  // gapf telemetry's --altitude is the same declaration as gapf run's.
  const CliResult t = runGapf("telemetry --input " + (kSource / "data/sample/flight-01/poses.jsonl").string() + " --out " +
                              (d / "t.csv").string() + " --altitude -1");
  EXPECT_EQ(t.exit_code, 2) << t.output;
  EXPECT_NE(t.output.find("--altitude"), std::string::npos) << t.output;
}

fs::path firstSampleFrame() {
  fs::path first;
  for (const auto& e : fs::directory_iterator(kSource / "data/sample/flight-01/frames"))
    if (first.empty() || e.path() < first) first = e.path();
  return first;
}

// The detector's settings (detect/src/params.cpp): an out-of-range value in a --config file's
// "detect" section or on the command line exits 2 naming the key or the option, for gapf detect
// and gapf run alike, before any output.
TEST(DetectorSettings, OutOfRangeValuesExitTwoNamingTheKey) {
  const fs::path d = scratch("detector-ranges");
  const std::string detect = "detect --input " + firstSampleFrame().string() + " --out " + (d / "det").string();
  const std::string run = runArgs(d / "out");
  for (const auto& [args, named] : std::vector<std::pair<std::string, std::string>>{
           {detect + " --iou 0", "--iou: must be a finite number in [0.01, 1], got '0'"},
           {detect + " --conf 1", "--conf: must be a finite number in [0, 0.999], got '1'"},
           {run + " --conf -0.1", "--conf: must be a finite number in [0, 0.999], got '-0.1'"}}) {
    const CliResult r = runGapf(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << args << "\n" << r.output;
  }
  const std::vector<std::pair<std::string, std::string>> files = {
      {R"({"detect": {"conf": 1.2}})", "detect.conf: must be in [0, 0.999]"},
      {R"({"detect": {"iou": 0}})", "detect.iou: must be in [0.01, 1]"},
      {R"({"detect": {"tiling": {"overlap": 0.95}}})", "detect.tiling.overlap: must be in [0, 0.9]"},
      {R"({"detect": {"confidence": 0.3}})", "detect.confidence: is not a known field"},
  };
  int i = 0;
  for (const auto& [text, named] : files) {
    const fs::path file = d / ("c" + std::to_string(i++) + ".json");
    std::ofstream(file) << text;
    for (const std::string& command : {detect, run}) {
      const CliResult r = runGapf(command + " --config " + file.string());
      EXPECT_EQ(r.exit_code, 2) << command << "\n" << text << "\n" << r.output;
      EXPECT_NE(r.output.find(file.string() + ": " + named), std::string::npos) << command << "\n" << text << "\n" << r.output;
    }
  }
  EXPECT_FALSE(fs::exists(d / "det"));
  EXPECT_FALSE(fs::exists(d / "out"));
}

// A --config file with every declared setting moved off its default, mapping's sections and the
// detector's, reads back as written: a loader that ignores the "detect" section (or a reader that
// ignores a key) fails here.
TEST(DetectorSettings, ConfigFileCarriesEveryNonDefaultValue) {
  const fs::path d = scratch("config-trip");
  const gapf::mapping::MappingConfig mapping = gapf::testing::perturbed(gapf::mapping::MappingConfig{});
  const gapf::detect::DetectorConfig detector = gapf::testing::perturbed(gapf::detect::DetectorConfig{});
  nlohmann::json file = gapf::writeParams(mapping);
  file["detect"] = gapf::detect::detectorConfigJson(detector);
  const nlohmann::json defaults = gapf::detect::detectorConfigJson(gapf::detect::DetectorConfig{});
  for (const auto& [key, value] : file["detect"].items())
    if (!value.is_object()) EXPECT_NE(value, defaults[key]) << key;
  std::ofstream(d / "all.json") << file.dump(2);
  const ConfigFile back = loadConfigFile(d / "all.json");
  EXPECT_EQ(gapf::detect::detectorConfigJson(back.detector), file["detect"]);
  file.erase("detect");
  EXPECT_EQ(gapf::writeParams(back.mapping), file);
  EXPECT_EQ(back.detector.conf_threshold, detector.conf_threshold);
  EXPECT_NE(back.detector.conf_threshold, gapf::detect::DetectorConfig{}.conf_threshold);
}

// The file's "detect" values reach the detector; an option given on the command line wins.
TEST(DetectorSettings, TheFileSetsTheDetectorAndAGivenOptionWins) {
  const fs::path d = scratch("detector-file");
  std::ofstream(d / "c.json") << R"({"detect": {"conf": 0.6, "iou": 0.3}, "fusion": {"gps_sigma_m": 2}})";
  const CliResult r = runGapf("detect --input " + firstSampleFrame().string() + " --out " + (d / "det").string() + " --config " +
                              (d / "c.json").string() + " --conf 0.5 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = nlohmann::json::parse(gapf::testing::slurp(d / "det/summary.json"));
  EXPECT_EQ(summary["thresholds"]["conf"], 0.5) << summary["thresholds"];  // the option
  EXPECT_EQ(summary["thresholds"]["iou"], 0.3) << summary["thresholds"];   // the file
}

// gapf plan's --planner, --seed and --time-limit are PlanConfig's declarations over the
// scenario's values: no default value in the help, the range from the declaration.
TEST(PlanSettings, HelpShowsTheDeclaredRangesAndTheScenarioDefault) {
  const CliResult r = runGapf("plan --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string& expected :
       {std::string("--planner NAME:{"), std::string("--seed UINT"), std::string("--time-limit NUMBER:> 0 (inf: no limit)"),
        std::string("Planning time budget in seconds (default: the scenario's)"), std::string("Random seed (default: the scenario's)")})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  EXPECT_EQ(r.output.find("--time-limit NUMBER:> 0 (inf: no limit)="), std::string::npos) << r.output;
}

// The library entry checks a RunConfig as the command line does: an InputError naming the key,
// before it looks at the input.
TEST(RunParams, RunBatchRefusesAnOutOfRangeConfigNamingTheKey) {
  const fs::path d = scratch("library");
  gapf::pipeline::RunConfig cfg;
  cfg.safety_radius = -1.0;
  int failures = 0;
  try {
    gapf::pipeline::runBatch(d / "no-such-input", d / "out", cfg, {}, failures);
    ADD_FAILURE() << "no error";
  } catch (const gapf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("safety_radius"), std::string::npos) << e.what();
  }
  cfg = {};
  cfg.planner = "astar";
  EXPECT_THROW(gapf::pipeline::runBatch(d / "no-such-input", d / "out", cfg, {}, failures), gapf::InputError);
  EXPECT_FALSE(fs::exists(d / "out"));
}

std::string helpLine(const std::string& help, const std::string& flag) {
  const size_t at = help.find("  " + flag + " ");
  if (at == std::string::npos) return "(no " + flag + ")";
  const size_t end = help.find('\n', at);
  std::string line = help.substr(at, end - at);
  line.erase(0, line.find_first_not_of(' ') + flag.size());
  return line.substr(line.find_first_not_of(' '));
}

// --quiet on every command, --no-timings on those that write seconds, with one help text each.
TEST(CommonFlags, EveryCommandTakesQuietWithOneHelpText) {
  std::string quiet_help;
  for (const char* command : {"run", "detect", "plan", "export", "plot", "telemetry"}) {
    const CliResult r = runGapf(std::string(command) + " --help");
    ASSERT_EQ(r.exit_code, 0) << command;
    const std::string line = helpLine(r.output, "--quiet");
    if (quiet_help.empty()) quiet_help = line;
    EXPECT_EQ(line, quiet_help) << command;
  }
  EXPECT_EQ(helpLine(runGapf("run --help").output, "--no-timings{false}"), helpLine(runGapf("plan --help").output, "--no-timings{false}"));

  // Quiet runs print nothing (their outputs are written).
  const fs::path d = scratch("quiet");
  const fs::path path = d / "path.json";
  CliResult r = runGapf("plan --scenario " + (kSource / "data/scenarios/paper-simple.json").string() + " --out " + path.string() +
                        " --no-timings --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  ASSERT_TRUE(fs::exists(path));
  r = runGapf("export --path " + path.string() + " --format csv --home 47,8,400 --out " + (d / "path.csv").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_TRUE(fs::exists(d / "path.csv"));
  r = runGapf("plot --path " + path.string() + " --out " + d.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  r = runGapf("telemetry --input " + (kSource / "data/sample/flight-01/poses.jsonl").string() + " --out " + (d / "t.csv").string() +
              " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_TRUE(fs::exists(d / "t.csv"));
  const fs::path frames = kSource / "data/sample/flight-01/frames";
  fs::path first;
  for (const auto& e : fs::directory_iterator(frames))
    if (first.empty() || e.path() < first) first = e.path();
  r = runGapf("detect --input " + first.string() + " --out " + (d / "det").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_TRUE(fs::exists(d / "det/summary.json"));
  // Without --quiet the same commands report.
  r = runGapf("plan --scenario " + (kSource / "data/scenarios/paper-simple.json").string() + " --out " + path.string() + " --no-timings");
  EXPECT_NE(r.output.find("written"), std::string::npos) << r.output;
}

}  // namespace
