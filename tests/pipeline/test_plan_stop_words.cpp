// A planner's status says what stopped it: on a 1e12 m world the time limit ends the search
// (status timeout, "stop condition"), not "node cap reached" after a handful of nodes; and with
// no time limit the search still ends at the node cap, so memory stays bounded.
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using gapf::testing::CliResult;
using gapf::testing::runGapf;
using nlohmann::json;

namespace {

class PlanStopWords : public gapf::testing::TempDirTest {
 protected:
  PlanStopWords() : TempDirTest("gapf_plan_stop_words_") {}
  // The SPEC's simple world stretched to 1e12 m, the goal far across it.
  std::string hugeWorld(const json& planners = nullptr) {
    std::ifstream in(fs::path(GAPF_SOURCE_DIR) / "data/scenarios/paper-simple.json");
    json s = json::parse(in);
    s["bounds"] = {{"min", {0, 0, 0}}, {"max", {1e12, 1e12, 1e12}}};
    s["goal"] = {9e11, 9e11, 5e11};
    if (!planners.is_null()) s["planners"] = planners;
    std::ofstream(dir_ / "huge.json") << s.dump();
    return (dir_ / "huge.json").string();
  }
};

TEST_F(PlanStopWords, TheDeadlineIsNamedAsTheDeadline) {
  const CliResult r = runGapf("plan --scenario " + hugeWorld() + " --time-limit 1 --no-timings --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(dir_ / "p.json");
  const json doc = json::parse(in);
  EXPECT_EQ(doc["status"], "timeout") << doc["message"];
  EXPECT_EQ(r.output.find("node cap"), std::string::npos) << r.output;
}

TEST_F(PlanStopWords, WithoutADeadlineTheNodeCapEndsTheSearch) {
  const json planners = {{"gapf", {{"connect", {{"max_nodes", 3}}}}}};
  const CliResult r = runGapf("plan --scenario " + hugeWorld(planners) + " --time-limit inf --tree --no-timings --out " +
                              (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(dir_ / "p.json");
  const json doc = json::parse(in);
  EXPECT_EQ(doc["status"], "infeasible") << doc["message"];
  EXPECT_NE(doc["message"].get<std::string>().find("node cap"), std::string::npos) << doc["message"];
}

}  // namespace
