// `gapf plan` end to end through the real executable: outputs, exit codes and messages.
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

using gapf::testing::slurp;
using CliRun = gapf::testing::CliResult;
using gapf::testing::runGapf;

class PlanCli : public gapf::testing::TempDirTest {
 protected:
  PlanCli() : TempDirTest("gapf-cli-") {}
  fs::path write(const std::string& name, const nlohmann::json& j) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << j.dump(2);
    return p;
  }
  static nlohmann::json base() {
    return {{"format", "gapf.scenario"}, {"version", 1}, {"bounds", {{"min", {0, 0, 0}}, {"max", {20, 20, 20}}}},
            {"start", {1, 1, 1}}, {"goal", {18, 18, 10}},
            {"obstacles", nlohmann::json::array({{{"id", "T1"}, {"shape", "sphere"}, {"class", "tree"}, {"center", {8, 12, 5}}, {"r", 1.0}, {"conf", 0.9}}})}};
  }
};

const std::string kComplex = std::string(GAPF_SOURCE_DIR) + "/data/scenarios/paper-complex.json";

}  // namespace

TEST_F(PlanCli, WritesAValidPathDocumentAndExitsZero) {
  const fs::path out = dir_ / "path.json";
  const CliRun r = runGapf("plan --scenario " + kComplex + " --seed 3 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("status     exact"), std::string::npos) << r.output;
  const auto doc = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(doc["format"], "gapf.path");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["status"], "exact");
  EXPECT_FALSE(doc["partial"].get<bool>());
  EXPECT_EQ(doc["planner"]["name"], "gapf");
  EXPECT_EQ(doc["seed"], 3);
  ASSERT_GE(doc["waypoints"].size(), 2u);
  EXPECT_EQ(doc["waypoints"].front()["stage"], "start");
  EXPECT_EQ(doc["waypoints"].back()["stage"], "goal");
  EXPECT_EQ(doc["waypoints"].back()["enu"], nlohmann::json::array({30.0, 25.0, 15.0}));
  EXPECT_EQ(doc["obstacles"].size(), 43u);
  EXPECT_GE(doc["min_clearance_m"].get<double>(), 0.3);
  EXPECT_GE(doc["length_m"].get<double>(), doc["straight_line_m"].get<double>());
}

TEST_F(PlanCli, SameSeedGivesByteIdenticalOutput) {
  const CliRun a = runGapf("plan --scenario " + kComplex + " --seed 9 --no-timings --out " + (dir_ / "a.json").string());
  const CliRun b = runGapf("plan --scenario " + kComplex + " --seed 9 --no-timings --out " + (dir_ / "b.json").string());
  ASSERT_EQ(a.exit_code, 0);
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_EQ(slurp(dir_ / "a.json"), slurp(dir_ / "b.json"));
}

TEST_F(PlanCli, MissingScenarioIsAClearError) {
  const CliRun r = runGapf("plan --scenario " + (dir_ / "nope.json").string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no such scenario file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
}

TEST_F(PlanCli, InvalidFieldIsNamed) {
  auto j = base();
  j["obstacles"][0]["r"] = -2;
  const CliRun r = runGapf("plan --scenario " + write("bad.json", j).string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("obstacles[0].r"), std::string::npos) << r.output;
  auto k = base();
  k["planners"] = {{"gapf", {{"subgaol_spacing", 1.0}}}};  // a typo is not silently ignored
  const CliRun r2 = runGapf("plan --scenario " + write("typo.json", k).string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.output.find("subgaol_spacing"), std::string::npos) << r2.output;
  const CliRun r3 = runGapf("plan --scenario " + write("notjson.json", "{").string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r3.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
}

TEST_F(PlanCli, StartOrGoalInsideAnObstacleOrOutOfBounds) {
  auto j = base();
  j["start"] = {8, 12, 5};
  CliRun r = runGapf("plan --scenario " + write("s.json", j).string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("start is closer than the safety radius"), std::string::npos) << r.output;
  j = base();
  j["goal"] = {18, 18, 30};
  r = runGapf("plan --scenario " + write("g.json", j).string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("goal is outside the world bounds"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
}

TEST_F(PlanCli, NoPathWithinTheStopConditionWritesThePartialPath) {
  auto j = base();
  // Seal the goal in a hollow box of six walls.
  j["goal"] = {10, 10, 10};
  auto& obs = j["obstacles"];
  obs = nlohmann::json::array();
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      std::vector<double> c{10, 10, 10}, size{3.8, 3.8, 3.8};
      c[axis] += side * 1.7;
      size[axis] = 0.4;
      obs.push_back({{"shape", "box"}, {"class", "building"}, {"center", c}, {"size", size}});
    }
  j["stop"] = {{"time_limit_s", 0.3}};
  const fs::path out = dir_ / "p.json";
  const CliRun r = runGapf("plan --scenario " + write("sealed.json", j).string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("partial path written"), std::string::npos) << r.output;
  const auto doc = nlohmann::json::parse(slurp(out));
  EXPECT_TRUE(doc["partial"].get<bool>());
  EXPECT_EQ(doc["status"], "timeout");
  EXPECT_GE(doc["waypoints"].size(), 1u);
}

TEST_F(PlanCli, UnknownPlannerIsAUsageError) {
  const CliRun r = runGapf("plan --scenario " + kComplex + " --planner astar --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 2);
  // The option's check comes from its declaration (PlanConfig, run_params.cpp), as gapf run's.
  EXPECT_NE(r.output.find("--planner: astar not in"), std::string::npos) << r.output;
}
