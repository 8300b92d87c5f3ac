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

struct Planned {
  CliResult run;
  json doc;  // its path.json
};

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
  // gapf plan on hugeWorld(planners) with --time-limit `limit`; no path reaches the goal (exit 1).
  Planned planHuge(const std::string& limit, const json& planners = nullptr) {
    Planned p;
    p.run = runGapf("plan --scenario " + hugeWorld(planners) + " --time-limit " + limit + " --no-timings --out " + (dir_ / "p.json").string());
    EXPECT_EQ(p.run.exit_code, 1) << p.run.output;
    std::ifstream in(dir_ / "p.json");
    p.doc = json::parse(in);
    return p;
  }
};

// A node cap no run can reach in half a second: the deadline stops the search, and says so.
TEST_F(PlanStopWords, TheDeadlineIsNamedAsTheDeadline) {
  const Planned p = planHuge("0.5", {{"gapf", {{"connect", {{"max_nodes", 1000000000}}}}}});
  EXPECT_EQ(p.doc["status"], "timeout") << p.doc["message"];
  EXPECT_EQ(p.run.output.find("node cap"), std::string::npos) << p.run.output;
}

// With no deadline the greedy connect walk of a tree is bounded by the node cap too; the message
// names the tree and the count.
TEST_F(PlanStopWords, WithoutADeadlineTheNodeCapEndsTheSearch) {
  const Planned p = planHuge("inf");
  EXPECT_EQ(p.doc["status"], "infeasible") << p.doc["message"];
  EXPECT_NE(p.doc["message"].get<std::string>().find("tree grew to 200000 nodes"), std::string::npos) << p.doc["message"];
}

TEST_F(PlanStopWords, ASmallNodeCapIsNamed) {
  const Planned p = planHuge("inf", {{"gapf", {{"connect", {{"max_nodes", 3}}}}}});
  EXPECT_EQ(p.doc["status"], "infeasible") << p.doc["message"];
  EXPECT_NE(p.doc["message"].get<std::string>().find("node cap"), std::string::npos) << p.doc["message"];
}

}  // namespace
