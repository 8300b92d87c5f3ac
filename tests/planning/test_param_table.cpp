// The one declaration of every planner parameter (params.hpp) drives the JSON reader, the writer,
// the constructor checks and the README table: these tests fail when any of them drifts.
#include "gapf/common/input_error.hpp"
#include "gapf/planning/baselines.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/params.hpp"
#include "gapf/planning/path_processing.hpp"
#include "gapf/planning/planners.hpp"
#include "param_perturb.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {

using namespace gapf::planning;
using nlohmann::json;

const std::string kBegin = "<!-- params:begin -->\n";
const std::string kEnd = "<!-- params:end -->";

// planning/README.md's table must be the generated one. On a mismatch, regenerate it with
//   GAPF_WRITE_PARAM_TABLE=1 build/tests/planning/planning_test_param_table
TEST(ParamTable, ReadmeTableIsTheGeneratedOne) {
  const std::string path = std::string(GAPF_SOURCE_DIR) + "/planning/README.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string readme = ss.str();
  const size_t b = readme.find(kBegin), e = readme.find(kEnd);
  ASSERT_NE(b, std::string::npos) << path << " has no " << kBegin;
  ASSERT_NE(e, std::string::npos) << path << " has no " << kEnd;
  ASSERT_LT(b, e);
  const std::string current = readme.substr(b + kBegin.size(), e - b - kBegin.size());
  const std::string generated = parameterTableMarkdown();
  if (current != generated && std::getenv("GAPF_WRITE_PARAM_TABLE") != nullptr) {
    readme.replace(b + kBegin.size(), e - b - kBegin.size(), generated);
    std::ofstream(path, std::ios::binary) << readme;
    GTEST_SKIP() << "rewrote the table in " << path;
  }
  EXPECT_EQ(current, generated) << "planning/README.md's parameter table is stale; regenerate it with\n"
                                   "  GAPF_WRITE_PARAM_TABLE=1 build/tests/planning/planning_test_param_table";
}

// Every JSON leaf of `a` differs from the same leaf of `b` (the keys are the same).
void expectEveryLeafDiffers(const json& a, const json& b, const std::string& where) {
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      expectEveryLeafDiffers(it.value(), b.at(it.key()), where + "." + it.key());
    }
  } else if (a.is_array() && a.size() == 2) {
    EXPECT_TRUE(a[0] != b[0] || a[1] != b[1]) << where;
  } else {
    EXPECT_NE(a, b) << where;
  }
}

// What the writer writes, the reader reads back, for every planner of the table, with every
// declared field moved off its default (tests/support/param_perturb.hpp): a reader that ignored
// any key, or a writer that dropped one, leaves that field at its default and fails here.
TEST(ParamTable, WriterAndReaderAgreeForEveryPlanner) {
  const PlannerConfigs defaults;
  for (const PlannerEntry& e : plannerTable()) {
    const std::string name = e.name;
    PlannerConfigs changed;
    gapf::testing::Perturb perturb;
    e.params(perturb, changed);
    visitParams(perturb, changed.post.*e.post);
    const json written = plannerConfigJson(name, changed);
    ASSERT_TRUE(written.is_object()) << name;
    ASSERT_TRUE(written.contains("post")) << name;
    expectEveryLeafDiffers(written, plannerConfigJson(name, defaults), name);  // the test moves every field
    PlannerConfigs back;
    applyPlannerJson(json{{name, written}}, "planners", back);
    EXPECT_EQ(plannerConfigJson(name, back), written) << name;
    EXPECT_NO_THROW(makePlanner(name, back)) << name;  // the moved values stay in range
  }
  // Spot checks through the structs themselves, not only through the writer.
  PlannerConfigs c;
  c.gapf.connect.candidates = 5;
  c.gapf.iapf.step = 0.3;
  c.apf_pso.k_rep_max = 33.0;
  PlannerConfigs back;
  applyPlannerJson(json{{"gapf", plannerConfigJson("gapf", c)}, {"apf_pso", plannerConfigJson("apf_pso", c)}}, "planners", back);
  EXPECT_EQ(back.gapf.connect.candidates, 5);
  EXPECT_DOUBLE_EQ(back.gapf.iapf.step, 0.3);
  EXPECT_DOUBLE_EQ(back.apf_pso.k_rep_max, 33.0);
}

std::string readerError(const std::string& text) {
  PlannerConfigs c;
  try {
    applyPlannerJson(json::parse(text), "planners", c);
  } catch (const gapf::InputError& e) {
    return e.field() + ": " + e.problem();
  }
  return "(accepted)";
}

std::string constructorError(const std::function<void()>& make) {
  try {
    make();
  } catch (const gapf::InputError& e) {  // a misuse at the constructor: exit 2 in the CLI
    return e.what();
  }
  return "(accepted)";
}

// The reader and the constructors check the same declared range.
TEST(ParamTable, ReaderAndConstructorCheckTheSameRanges) {
  EXPECT_EQ(readerError(R"({"apf": {"step": 0}})"), "planners.apf.step: must be > 0");
  EXPECT_EQ(constructorError([] {
              ApfConfig c;
              c.step = 0.0;
              ApfPlanner("apf", c);
            }),
            "apf: step must be > 0");
  EXPECT_EQ(readerError(R"({"gapf": {"connect": {"candidates": 0}}})"), "planners.gapf.connect.candidates: must be >= 1");
  EXPECT_EQ(constructorError([] {
              GapfConfig c;
              c.connect.candidates = 0;
              GapfPlanner g(c);
            }),
            "gapf: connect.candidates must be >= 1");
  EXPECT_EQ(readerError(R"({"irrt": {"goal_bias": 1.5}})"), "planners.irrt.goal_bias: must be in [0, 1]");
  EXPECT_EQ(constructorError([] {
              RrtConfig c;
              c.goal_bias = -0.1;
              RrtPlanner("irrt", c);
            }),
            "irrt: goal_bias must be in [0, 1]");
  EXPECT_EQ(readerError(R"({"gapf": {"connect": {"short_step": -1}}})"), "planners.gapf.connect.short_step: must be >= 0 (0: off)");
  EXPECT_EQ(readerError(R"({"gapf": {"global": "astar"}})"), "planners.gapf.global: 'astar' is not one of connect, irrt");
  EXPECT_EQ(readerError(R"({"apf_pso": {"k_att_range": [20, 2]}})"), "planners.apf_pso.k_att_range: must satisfy 0 < min <= max");
  EXPECT_EQ(constructorError([] {
              ApfPsoConfig c;
              c.k_att_min = 20.0;
              c.k_att_max = 2.0;
              ApfPsoPlanner p(c);
            }),
            "apf_pso: k_att_range must satisfy 0 < min <= max");
  EXPECT_EQ(readerError(R"({"mod_rrt_star": {"post": {"shortcut_rounds": 0}}})"),
            "planners.mod_rrt_star.post.shortcut_rounds: must be >= 1");
  EXPECT_EQ(readerError(R"({"apf": {"stall_window": 0}})"), "planners.apf.stall_window: must be >= 1");
  EXPECT_EQ(readerError(R"({"apf": {"goal_tolerance": 0.2}})"), "planners.apf.goal_tolerance: is not a known field");
  EXPECT_EQ(readerError(R"({"astar": {}})"), "planners.astar: is not a known field");
  // Every default is in its own range.
  const PlannerConfigs defaults;
  for (const std::string& name : plannerNames()) EXPECT_NO_THROW(makePlanner(name, defaults)) << name;
}

// One table: every factory name is a JSON section and has its post-processing settings.
TEST(ParamTable, PlannerTableIsTheOneList) {
  const PlannerConfigs defaults;
  for (const PlannerEntry& e : plannerTable()) {
    EXPECT_EQ(findPlanner(e.name), &e);
    EXPECT_EQ(makePlanner(e.name, defaults)->name(), e.name);
    const PathProcessingConfig& post = defaults.post.*e.post;
    EXPECT_EQ(&pathProcessingFor(e.name, defaults.post), &post) << e.name;
    EXPECT_EQ(plannerConfigJson(e.name, defaults)["post"]["smooth"], post.smooth) << e.name;
  }
  EXPECT_EQ(findPlanner("astar"), nullptr);
  EXPECT_TRUE(plannerConfigJson("astar", defaults).empty());
}

}  // namespace
