// gapf detect --out is replaced as a whole (staged beside it, then renamed into place, like a
// run's sequence): a rerun that fails half-way leaves the earlier folder as it was, never its
// summary.json beside half-rewritten frame files. A folder that holds the input, or other files
// than a detect output, is refused (exit 2) rather than swapped away.
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace gapf::testing;

namespace {

class DetectOutputFolder : public SampleRunTest {
 protected:
  DetectOutputFolder() : SampleRunTest("gapf-detect-out-") {}
  std::string detect(const fs::path& frames, const fs::path& out, const std::string& extra = "") const {
    return "detect --model " + kModel.string() + " --input " + frames.string() + " --out " + out.string() + extra;
  }
};

TEST_F(DetectOutputFolder, AFailedRerunLeavesTheEarlierFolderWhole) {
  const fs::path first = cutSample(dir_ / "first", 0, 2) / "frames";
  const fs::path second = cutSample(dir_ / "second", 2, 2) / "frames";
  const fs::path out = dir_ / "out";
  const CliResult ok = runGapf(detect(first, out));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const std::string summary = slurp(out / "summary.json");
  std::vector<std::string> before;
  for (const auto& e : fs::directory_iterator(out)) before.push_back(e.path().filename().string());

  // The rerun's annotated JPEGs (about 100 KB each) exceed a 64 KB file-size limit (EFBIG, a
  // device error as a full disk is): exit 4 after its first frame's JSON was written.
  const CliResult full = runGapfUnderFileSizeLimit(detect(second, out, " --annotate"), 128);
  EXPECT_EQ(full.exit_code, 4) << full.output;

  EXPECT_EQ(slurp(out / "summary.json"), summary);
  std::vector<std::string> after;
  for (const auto& e : fs::directory_iterator(out)) after.push_back(e.path().filename().string());
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(after, before);  // none of the rerun's frame files
  for (const auto& e : fs::directory_iterator(dir_))  // no staging folder left
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  // A rerun that succeeds replaces it whole: the first run's frame files are gone.
  const CliResult again = runGapf(detect(second, out));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(fs::exists(out / "frame_0000.json"));
  EXPECT_TRUE(fs::exists(out / "frame_0002.json"));
}

TEST_F(DetectOutputFolder, AFolderThatIsNotADetectOutputOrHoldsTheInputIsRefused) {
  const fs::path frames = cutSample(dir_ / "seq", 0, 1) / "frames";
  fs::create_directories(dir_ / "mine");
  std::ofstream(dir_ / "mine/notes.txt") << "keep me";
  const CliResult other = runGapf(detect(frames, dir_ / "mine"));
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("not a gapf detect output"), std::string::npos) << other.output;
  EXPECT_EQ(slurp(dir_ / "mine/notes.txt"), "keep me");

  for (const fs::path& out : {frames, dir_ / "seq"}) {
    const CliResult inside = runGapf(detect(frames, out));
    EXPECT_EQ(inside.exit_code, 2) << inside.output;
    EXPECT_NE(inside.output.find("holds the input"), std::string::npos) << inside.output;
    EXPECT_TRUE(fs::exists(frames / "frame_0000.jpg"));
  }
}

}  // namespace
