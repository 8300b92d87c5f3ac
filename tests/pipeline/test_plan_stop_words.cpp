// A planner's status says what stopped it: the time limit (status timeout) or the node cap
// (infeasible, naming the tree and the count); and with no time limit the search still ends at
// the node cap, so memory stays bounded (a 1e12 m world).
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

// A node cap no run can reach in half a second: the deadline stops the search, and says so.
TEST_F(PlanStopWords, TheDeadlineIsNamedAsTheDeadline) {
  const json planners = {{"gapf", {{"connect", {{"max_nodes", 1000000000}}}}}};
  const CliResult r = runGapf("plan --scenario " + hugeWorld(planners) + " --time-limit 0.5 --no-timings --out " +
                              (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(dir_ / "p.json");
  const json doc = json::parse(in);
  EXPECT_EQ(doc["status"], "timeout") << doc["message"];
  EXPECT_EQ(r.output.find("node cap"), std::string::npos) << r.output;
}

// With no deadline the greedy connect walk of a tree is bounded by the node cap too; the message
// names the tree and the count.
TEST_F(PlanStopWords, WithoutADeadlineTheNodeCapEndsTheSearch) {
  const CliResult r = runGapf("plan --scenario " + hugeWorld() + " --time-limit inf --no-timings --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(dir_ / "p.json");
  const json doc = json::parse(in);
  EXPECT_EQ(doc["status"], "infeasible") << doc["message"];
  EXPECT_NE(doc["message"].get<std::string>().find("tree grew to 200000 nodes"), std::string::npos) << doc["message"];
}

TEST_F(PlanStopWords, ASmallNodeCapIsNamed) {
  const json planners = {{"gapf", {{"connect", {{"max_nodes", 3}}}}}};
  const CliResult r = runGapf("plan --scenario " + hugeWorld(planners) + " --time-limit inf --no-timings --out " +
                              (dir_ / "p.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(dir_ / "p.json");
  const json doc = json::parse(in);
  EXPECT_EQ(doc["status"], "infeasible") << doc["message"];
  EXPECT_NE(doc["message"].get<std::string>().find("node cap"), std::string::npos) << doc["message"];
}

}  // namespace
