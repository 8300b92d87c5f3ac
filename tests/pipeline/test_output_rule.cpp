// The output rule (README "Outputs"; gapf/common/atomic_file.hpp), through the real executable:
// a regular file or a new name is replaced atomically; `-`, /dev/stdout, character devices and
// FIFOs are written through as streams and stay what they are; a symlink is written through to
// its target; an output that is the same file as an input is refused with exit 2. The device
// tests need root (as CI runs) to be meaningful: as another user /dev is not writable anyway,
// and they are skipped.
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include "gapf/common/atomic_file.hpp"

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <future>
#include <string>

namespace fs = std::filesystem;
using namespace gapf::testing;

namespace {

const fs::path kSource = GAPF_SOURCE_DIR;
const std::string kScenario = (kSource / "data/scenarios/paper-simple.json").string();
const std::string kHome = " --home 47.397742,8.545594,488";

bool isCharDevice(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

ino_t inodeOf(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? st.st_ino : 0;
}

class OutputRule : public gapf::testing::TempDirTest {
 protected:
  OutputRule() : TempDirTest("gapf_output_rule_") {}
  // A path document to export.
  fs::path planned() {
    const fs::path p = dir_ / "path.json";
    const CliResult r = runGapf("plan --scenario " + kScenario + " --no-timings --out " + p.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return p;
  }
};

TEST_F(OutputRule, ARegularFileIsReplacedAtomically) {
  const fs::path out = dir_ / "mission.plan";
  std::ofstream(out) << "old";
  const ino_t before = inodeOf(out);
  const fs::path path = planned();
  const CliResult r = runGapf("export --path " + path.string() + " --format plan" + kHome + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(inodeOf(out), before);  // a new file renamed over the old one
  EXPECT_EQ(nlohmann::json::parse(slurp(out)).at("fileType"), "Plan");
  for (const auto& e : fs::directory_iterator(dir_))  // no temporary left
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(OutputRule, DashWritesToStdoutAndTheSummaryToStderr) {
  const fs::path path = planned();
  const int code = runGapfRedirected("export --path " + path.string() + " --format plan" + kHome + " --out -", dir_ / "stdout",
                                 dir_ / "stderr");
  ASSERT_EQ(code, 0) << slurp(dir_ / "stderr");
  EXPECT_FALSE(fs::exists("-"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "stdout")).at("fileType"), "Plan");  // stdout is the plan alone
  EXPECT_NE(slurp(dir_ / "stderr").find("waypoints"), std::string::npos);
}

TEST_F(OutputRule, DevStdoutIsAStreamAndStaysASymlink) {
  const fs::path path = planned();
  const bool was_link = fs::is_symlink("/dev/stdout");
  const int code = runGapfRedirected("export --path " + path.string() + " --format csv" + kHome + " --out /dev/stdout",
                                 dir_ / "stdout", dir_ / "stderr");
  ASSERT_EQ(code, 0) << slurp(dir_ / "stderr");
  EXPECT_EQ(slurp(dir_ / "stdout").rfind("index,stage,e,n,u,lat,lon,alt_rel\n", 0), 0u) << slurp(dir_ / "stdout");
  EXPECT_EQ(fs::is_symlink("/dev/stdout"), was_link);
}

TEST_F(OutputRule, CharacterDevicesAreWrittenThroughNotReplaced) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (as CI runs): only root could replace a device";
  ASSERT_TRUE(isCharDevice("/dev/null"));
  const CliResult null = runGapf("plan --scenario " + kScenario + " --no-timings --out /dev/null");
  EXPECT_EQ(null.exit_code, 0) << null.output;
  EXPECT_TRUE(isCharDevice("/dev/null"));
  if (!isCharDevice("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  // /dev/full: every write fails with ENOSPC, a device error (exit 4), and it stays a device.
  const CliResult full = runGapf("plan --scenario " + kScenario + " --no-timings --out /dev/full");
  EXPECT_EQ(full.exit_code, 4) << full.output;
  EXPECT_NE(full.output.find("/dev/full"), std::string::npos) << full.output;
  EXPECT_NE(full.output.find("No space left on device"), std::string::npos) << full.output;
  EXPECT_TRUE(isCharDevice("/dev/full"));
}

TEST_F(OutputRule, AFifoIsWrittenThrough) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto reader = std::async(std::launch::async, [&] { return slurp(fifo); });
  const CliResult r = runGapf("plan --scenario " + kScenario + " --no-timings --out " + fifo.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string got = reader.get();
  EXPECT_EQ(nlohmann::json::parse(got).at("format"), "gapf.path");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST_F(OutputRule, ASymlinkIsWrittenThroughToItsTarget) {
  fs::create_directories(dir_ / "real");
  std::ofstream(dir_ / "real/target.json") << "old";
  fs::create_symlink("real/target.json", dir_ / "link.json");  // relative, as users make them
  const CliResult r = runGapf("plan --scenario " + kScenario + " --no-timings --out " + (dir_ / "link.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "real/target.json")).at("format"), "gapf.path");
  for (const auto& e : fs::directory_iterator(dir_ / "real"))  // replaced atomically there
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  // A dangling link: its target is created, as a shell's > would.
  fs::create_symlink("real/new.json", dir_ / "dangling.json");
  EXPECT_EQ(runGapf("plan --scenario " + kScenario + " --no-timings --out " + (dir_ / "dangling.json").string()).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(dir_ / "dangling.json"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "real/new.json"));

  // A loop: exit 2 naming the output.
  fs::create_symlink("b.json", dir_ / "a.json");
  fs::create_symlink("a.json", dir_ / "b.json");
  const CliResult loop = runGapf("plan --scenario " + kScenario + " --no-timings --out " + (dir_ / "a.json").string());
  EXPECT_EQ(loop.exit_code, 2) << loop.output;
  EXPECT_NE(loop.output.find("a.json"), std::string::npos) << loop.output;
  EXPECT_TRUE(fs::is_symlink(dir_ / "a.json"));
}

TEST_F(OutputRule, AnOutputThatIsAnInputIsRefused) {
  const fs::path path = planned();
  const std::string before = slurp(path);
  const CliResult same = runGapf("export --path " + path.string() + " --format geojson" + kHome + " --out " + path.string());
  EXPECT_EQ(same.exit_code, 2) << same.output;
  EXPECT_NE(same.output.find("same file as the input"), std::string::npos) << same.output;
  EXPECT_EQ(slurp(path), before);

  fs::create_symlink(path.filename(), dir_ / "alias.json");  // the same file under another name
  const CliResult alias = runGapf("export --path " + path.string() + " --format csv" + kHome + " --out " + (dir_ / "alias.json").string());
  EXPECT_EQ(alias.exit_code, 2) << alias.output;
  EXPECT_EQ(slurp(path), before);

  fs::copy_file(kScenario, dir_ / "scenario.json");
  const std::string scenario = (dir_ / "scenario.json").string();
  const CliResult plan = runGapf("plan --scenario " + scenario + " --out " + scenario);
  EXPECT_EQ(plan.exit_code, 2) << plan.output;
  EXPECT_EQ(slurp(scenario), slurp(kScenario));

  std::ofstream(dir_ / "poses.csv") << "frame,lat,lon,alt\n0,47.0,8.0,30\n1,47.0001,8.0,30\n";
  const std::string poses = (dir_ / "poses.csv").string();
  const std::string poses_before = slurp(poses);
  const CliResult tel = runGapf("telemetry --input " + poses + " --out " + poses);
  EXPECT_EQ(tel.exit_code, 2) << tel.output;
  EXPECT_EQ(slurp(poses), poses_before);
}

TEST_F(OutputRule, ResolveOutputNamesEachKind) {
  using Kind = gapf::OutputTarget::Kind;
  EXPECT_EQ(gapf::resolveOutput("-").fd, 1);
  EXPECT_EQ(gapf::resolveOutput("/dev/stdout").fd, 1);
  EXPECT_EQ(gapf::resolveOutput("/dev/stderr").fd, 2);
  EXPECT_EQ(gapf::resolveOutput("/dev/fd/7").fd, 7);
  EXPECT_EQ(gapf::resolveOutput(dir_ / "new.json").kind, Kind::Atomic);
  EXPECT_EQ(gapf::resolveOutput("/dev/null").kind, Kind::Stream);
  EXPECT_THROW(gapf::resolveOutput(dir_), gapf::OutputError);  // a directory
  fs::create_symlink("x/../y.json", dir_ / "l.json");
  EXPECT_EQ(gapf::resolveOutput(dir_ / "l.json").path, dir_ / "x/../y.json");
}

}  // namespace
