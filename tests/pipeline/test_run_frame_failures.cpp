// One frame never ends a batch: a frame the decoder refuses (above CV_IO_MAX_IMAGE_PIXELS), a
// symlink loop among the frames and a folder name that is not UTF-8 are skipped and counted (or
// carried through) by gapf run and gapf detect, with no internal error (exit 3).
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf::testing;

namespace {

// A BMP header of a 100000 x 100000 24-bit image (no pixel data: the size alone is refused,
// as for a 100000 x 100000 PNG: 1e10 pixels > CV_IO_MAX_IMAGE_PIXELS = 2^30).
std::string hugeBmpHeader() {
  std::string b(54, '\0');
  auto put32 = [&](size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  };
  b[0] = 'B';
  b[1] = 'M';
  put32(2, 54);      // file size (as written)
  put32(10, 54);     // pixel data offset
  put32(14, 40);     // BITMAPINFOHEADER
  put32(18, 100000); // width
  put32(22, 100000); // height
  b[26] = 1;         // planes
  b[28] = 24;        // bits per pixel
  return b;
}

class FrameFailures : public SampleRunTest {
 protected:
  FrameFailures() : SampleRunTest("gapf-frame-failures-") {}
  std::string run(const fs::path& input, const fs::path& out) const {
    return "run --input " + input.string() + " --model " + kModel.string() + " --mission " + kMission.string() + " --out " +
           out.string() + " --no-timings --quiet --allow-unobserved";
  }
  // gapf detect over the sequence's frames into dir_/det.
  CliResult detectFrames(const fs::path& seq) const {
    return runGapf("detect --model " + kModel.string() + " --input " + (seq / "frames").string() + " --out " + (dir_ / "det").string());
  }
};

// Exit `code`, and never the internal error (exit 3) on the way.
void expectExit(const CliResult& r, int code) {
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

TEST_F(FrameFailures, AFrameAboveTheDecoderLimitIsSkippedAndCounted) {
  const fs::path seq = cutSample(dir_ / "in/huge", 0, 4);
  std::ofstream(seq / "frames/frame_0002.jpg", std::ios::binary | std::ios::trunc) << hugeBmpHeader();
  const CliResult r = runGapf(run(seq, dir_ / "out"));
  expectExit(r, 0);
  const json path = readJson(dir_ / "out/huge/path.json");
  EXPECT_EQ(path["sequence"]["frames_used"], 3);
  ASSERT_EQ(path["sequence"]["skipped"].size(), 1u);
  EXPECT_EQ(path["sequence"]["skipped"][0]["frame"], "frame_0002.jpg");
  EXPECT_NE(path["sequence"]["skipped"][0]["reason"].get<std::string>().find("not decodable"), std::string::npos)
      << path["sequence"]["skipped"];

  // gapf detect: the frame skipped and counted (exit 1: some frames skipped), the others written.
  const CliResult d = detectFrames(seq);
  expectExit(d, 1);
  const json summary = readJson(dir_ / "det/summary.json");
  EXPECT_EQ(summary["frames"].size(), 3u) << summary.dump();
  ASSERT_EQ(summary["skipped"].size(), 1u) << summary.dump();
  EXPECT_NE(summary["skipped"][0].dump().find("not decodable"), std::string::npos) << summary.dump();
}

TEST_F(FrameFailures, ASymlinkLoopAmongTheFramesIsSkippedWithItsReason) {
  const fs::path seq = cutSample(dir_ / "in/loop", 0, 4);
  fs::create_symlink("frame_9999.jpg", seq / "frames/frame_9999.jpg");  // itself: ELOOP
  const CliResult r = runGapf(run(seq, dir_ / "out"));
  expectExit(r, 0);
  const json path = readJson(dir_ / "out/loop/path.json");
  EXPECT_EQ(path["sequence"]["frames_used"], 4);
  ASSERT_EQ(path["sequence"]["skipped"].size(), 1u);
  EXPECT_NE(path["sequence"]["skipped"][0]["reason"].get<std::string>().find("symbolic links"), std::string::npos)
      << path["sequence"]["skipped"];

  const CliResult d = detectFrames(seq);
  expectExit(d, 1);
  EXPECT_NE(d.output.find("symbolic links"), std::string::npos) << d.output;

  // The input itself a loop: exit 2 with the OS reason.
  fs::create_symlink("self", dir_ / "self");
  const CliResult self = runGapf(run(dir_ / "self", dir_ / "out2"));
  EXPECT_EQ(self.exit_code, 2) << self.output;
  EXPECT_NE(self.output.find("symbolic links"), std::string::npos) << self.output;
}

TEST_F(FrameFailures, AFolderNameThatIsNotUtf8IsCarriedThrough) {
  const std::string name = "seq-\xff\xfe";  // Latin-1 bytes, not UTF-8
  const fs::path seq = cutSample(dir_ / "in" / name, 0, 4);
  const CliResult r = runGapf(run(dir_ / "in", dir_ / "out"));
  expectExit(r, 0);
  ASSERT_TRUE(fs::exists(dir_ / "out" / name / "path.json"));
  const json path = readJson(dir_ / "out" / name / "path.json");  // valid JSON: the bytes replaced
  EXPECT_EQ(path["status"], "exact");

  const CliResult d = detectFrames(seq);
  expectExit(d, 0);
  EXPECT_EQ(readJson(dir_ / "det/summary.json")["frames"].size(), 4u);
}

}  // namespace
