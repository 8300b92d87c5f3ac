// Every documented exit code of gapf (README "Exit codes"), from the real executable. Exceptions
// become exit codes in pipeline/main.cpp alone. Which test covers which code:
//   0   here (Success)                      1   here (PartialPathIsOne)
//   2   here (BadInputIsTwo, UsageIsTwo)    3   ExceptionsMapToTheDocumentedCodes: no honest way to make
//                                               the executable fail internally from the outside, so the
//                                               one mapping main() uses is tested directly
//   4   here (AFileSizeLimitIsFour, no root needed); the tmpfs full disk in test_run_hardening
//   130 here (SigintIs130)                  143 test_run.cpp (SIGTERM mid-batch, then resume)
#include "gapf_cli.hpp"
#include "temp_dir_test.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/commands.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;
using gapf::testing::CliResult;
using gapf::testing::runGapf;
using gapf::testing::runGapfUnderFileSizeLimit;

namespace {

const fs::path kSource = GAPF_SOURCE_DIR;
const std::string kScenario = (kSource / "data/scenarios/paper-simple.json").string();

fs::path scratch(const std::string& name) { return gapf::testing::scratchFolder("gapf_exit_codes_", name); }

// main()'s catch (...) hands every exception to exitCodeOfCurrentException: the code and the message.
TEST(ExitCodes, ExceptionsMapToTheDocumentedCodes) {
  auto codeOf = [](auto thrown, std::string* said) {
    std::ostringstream err;
    int code = -1;
    try {
      throw thrown;
    } catch (...) {
      code = gapf::pipeline::exitCodeOfCurrentException(err);
    }
    *said = err.str();
    return code;
  };
  std::string said;
  EXPECT_EQ(codeOf(gapf::InputError("must be > 0", {"mission.json", 0, "altitude"}), &said), 2);
  EXPECT_EQ(said, "gapf: error: mission.json: altitude: must be > 0\n");
  EXPECT_EQ(codeOf(gapf::OutputError("out/path.json: No space left on device", ENOSPC), &said), 4);
  EXPECT_NE(said.find("No space left"), std::string::npos);
  EXPECT_EQ(codeOf(gapf::OutputError("out/path.json: Not a directory", ENOTDIR), &said), 2);
  EXPECT_EQ(codeOf(std::logic_error("index out of range"), &said), 3);
  EXPECT_EQ(said, "gapf: internal error: index out of range\n");
  EXPECT_EQ(codeOf(42, &said), 3);
  EXPECT_EQ(codeOf(gapf::pipeline::Interrupted(SIGINT), &said), 130);
  EXPECT_EQ(codeOf(gapf::pipeline::Interrupted(SIGTERM), &said), 143);
}

TEST(ExitCodes, Success) {
  EXPECT_EQ(runGapf("--version").exit_code, 0);
  const fs::path d = scratch("ok");
  const CliResult r = runGapf("plan --scenario " + kScenario + " --no-timings --out " + (d / "path.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "path.json"));
}

// The job ran but did not fully succeed: a time budget far too short for a path, the partial path
// written and marked partial.
TEST(ExitCodes, PartialPathIsOne) {
  const fs::path d = scratch("partial");
  const CliResult r = runGapf("plan --scenario " + kScenario + " --time-limit 1e-9 --no-timings --out " + (d / "path.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(gapf::testing::slurp(d / "path.json").find("\"partial\": true"), std::string::npos);
}

// Bad input from every reader family: the message names the file, exit 2, never 3.
TEST(ExitCodes, BadInputIsTwo) {
  const fs::path d = scratch("bad");
  std::ofstream(d / "bad.srt") << "1\n00:00:00,000 --> 00:00:01,000\n[latitude: 95.0] [longitude: 2] [altitude: 3]\n";
  std::ofstream(d / "bad.json") << "{not json";
  const std::string missing = (d / "missing.srt").string();
  for (const std::string& args :
       {"telemetry --input " + missing + " --out " + (d / "t.csv").string(),                      // a missing file (pipeline)
        "telemetry --input " + (d / "bad.srt").string() + " --out " + (d / "t.csv").string(),     // a bad SRT (mapping)
        "export --path " + (d / "bad.json").string() + " --format csv --out " + (d / "x.csv").string(),  // a bad document
        "detect --model " + (d / "bad.json").string() + " --input " + (d / "bad.json").string(),  // not a model (detect)
        "run --input " + (kSource / "data/sample/flight-01").string() + " --model " + (kSource / "models/gapf-yolov8n.onnx").string() +
            " --camera " + (d / "bad.json").string() + " --start 0,0,5 --goal 1,1,5 --out " + (d / "run").string()}) {
    const CliResult r = runGapf(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("gapf: error: "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
  const CliResult srt = runGapf("telemetry --input " + (d / "bad.srt").string() + " --out " + (d / "t.csv").string());
  EXPECT_NE(srt.output.find((d / "bad.srt").string() + ":1: "), std::string::npos) << srt.output;  // file:line
}

TEST(ExitCodes, UsageIsTwo) {
  const CliResult none = runGapf("");
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("Usage:"), std::string::npos) << none.output;  // `gapf` alone: the usage
  EXPECT_NE(none.output.find("run"), std::string::npos) << none.output;
  EXPECT_EQ(runGapf("plan --no-such-option").exit_code, 2);
  EXPECT_EQ(runGapf("--log-level loud plan --scenario " + kScenario).exit_code, 2);
}

// An output that cannot be written because of the device: here a file-size limit (EFBIG, as a
// quota would), which needs no root, unlike the full tmpfs of test_run_hardening.
TEST(ExitCodes, AFileSizeLimitIsFour) {
  const fs::path d = scratch("efbig");
  const CliResult r = runGapfUnderFileSizeLimit("plan --scenario " + kScenario + " --tree --out " + (d / "path.json").string(), 1);
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "path.json"));
}

// SIGINT during gapf run: the sequence abandoned, exit 128 + 2.
TEST(ExitCodes, SigintIs130) {
  const fs::path d = scratch("sigint");
  const fs::path log = d / "log.txt";
  const std::string input = (kSource / "data/sample/flight-01").string();
  const std::string model = (kSource / "models/gapf-yolov8n.onnx").string();
  const std::string mission = (kSource / "data/sample/mission.json").string();
  const std::string out = (d / "out").string();
  const pid_t pid = gapf::testing::spawnGapf(
      {"run", "--input", input, "--model", model, "--mission", mission, "--out", out, "--keyframes", "all"}, log);
  ASSERT_GE(pid, 0);
  // Once the model is loaded (its log line), the batch's signal handler is in place.
  for (int i = 0; i < 6000 && gapf::testing::slurp(log).find("detector:") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string said = gapf::testing::slurp(log);
  ASSERT_TRUE(WIFEXITED(status)) << "gapf did not exit by itself after SIGINT\n" << said;
  EXPECT_EQ(WEXITSTATUS(status), 130) << said;
  EXPECT_NE(said.find("SIGINT"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(d / "out/flight-01/path.json"));
}

}  // namespace
