// `gapf plan` at the edges of its numeric options and of the world's scale: bad --time-limit / --seed values are usage errors naming the option; huge bounds give
// the right start and return on time; time limits beyond the clock's range mean no deadline.
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <initializer_list>

namespace fs = std::filesystem;
using gapf::testing::runGapf;
using gapf::testing::slurp;

namespace {

const std::string kSimple = std::string(GAPF_SOURCE_DIR) + "/data/scenarios/paper-simple.json";

class PlanLimits : public gapf::testing::TempDirTest {
 protected:
  PlanLimits() : TempDirTest("gapf-limits-") {}
  // Each of `values` for `option` is a usage error (exit 2) naming the option, and nothing is written.
  void expectUsageErrors(const std::string& option, std::initializer_list<const char*> values) {
    for (const char* v : values) {
      const fs::path out = dir_ / "p.json";
      const auto r = runGapf("plan --scenario " + kSimple + " " + option + " " + v + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << option << " " << v << ": " << r.output;
      EXPECT_NE(r.output.find(option), std::string::npos) << option << " " << v << ": " << r.output;
      EXPECT_FALSE(fs::exists(out)) << option << " " << v;
    }
  }
};

}  // namespace

TEST_F(PlanLimits, ATimeLimitOfZeroNegativeOrNanIsAUsageError) {
  expectUsageErrors("--time-limit", {"0", "-1", "nan", "-inf", "abc"});
}

TEST_F(PlanLimits, ANegativeOrOverflowingSeedIsAUsageError) {
  expectUsageErrors("--seed", {"-1", "99999999999999999999", "18446744073709551616", "1.5", "x"});
  // The largest seed is a seed.
  const fs::path out = dir_ / "max.json";
  const auto r = runGapf("plan --scenario " + kSimple + " --seed 18446744073709551615 --no-timings --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(out))["seed"].get<std::uint64_t>(), 18446744073709551615ull);
}

TEST_F(PlanLimits, InfiniteAndHugeTimeLimitsMeanNoDeadline) {
  // duration_cast overflowed here, so the planner timed out at once.
  for (const char* v : {"inf", "1e10"}) {
    const fs::path out = dir_ / "p.json";
    const auto r = runGapf("plan --scenario " + kSimple + " --time-limit " + v + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << v << ": " << r.output;
    EXPECT_EQ(nlohmann::json::parse(slurp(out))["status"], "exact") << v;
  }
}

TEST_F(PlanLimits, HugeBoundsGiveTheRightStartAndReturnOnTime) {
  // paper-simple with bounds.max[0] of 1e308 (start came out as [11, 1.4e-321, ...]), 1e12 (ran
  // past 60 s with --time-limit 2) and 1e6.
  auto scenario = nlohmann::json::parse(slurp(kSimple));
  const std::vector<double> start = scenario["start"].get<std::vector<double>>();
  for (double extent : {1e308, 1e12, 1e6}) {
    scenario["bounds"]["max"][0] = extent;
    const fs::path file = dir_ / "huge.json", out = dir_ / "p.json";
    std::ofstream(file) << scenario.dump(2);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = runGapf("plan --scenario " + file.string() + " --time-limit 1 --out " + out.string());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LE(elapsed, 1.0 + 2.0) << extent;  // the deadline plus a slack for process start-up and output
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << extent << ": " << r.output;
    const auto doc = nlohmann::json::parse(slurp(out));
    EXPECT_EQ(doc["waypoints"][0]["enu"].get<std::vector<double>>(), start) << extent;
    EXPECT_EQ(doc["waypoints"][0]["stage"], "start") << extent;
  }
}
