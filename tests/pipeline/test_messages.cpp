// What gapf says about bad input: user bytes quoted safely (control bytes and non-UTF-8 escaped,
// long messages cut), the right words for a folder or a video where a file was expected, and no
// third-party library chatter (OpenCV/FFmpeg/GStreamer "[ERROR]" lines) unless --verbose.
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include "gapf/pipeline/commands.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace gapf::testing;

namespace {

class Messages : public TempDirTest {
 protected:
  Messages() : TempDirTest("gapf-messages-") {}
};

TEST(TerminalSafe, KeepsUtf8AndEscapesTheRest) {
  using gapf::pipeline::terminalSafe;
  EXPECT_EQ(terminalSafe("Z\xc3\xbcrich: bad"), "Z\xc3\xbcrich: bad");
  EXPECT_EQ(terminalSafe("a\x1b[31mb"), "a\\x1b[31mb");
  EXPECT_EQ(terminalSafe("\xff\xfe ok\r"), "\\xff\\xfe ok\\x0d");
  EXPECT_EQ(terminalSafe("\xc3"), "\\xc3");  // a cut sequence
  EXPECT_EQ(terminalSafe(std::string(5000, 'x'), 100), std::string(100, 'x') + "...");
}

TEST_F(Messages, BinaryGarbageIsNeverPrintedRaw) {
  for (const std::string ext : {".srt", ".csv", ".jsonl"}) {
    std::ofstream(dir_ / ("g" + ext), std::ios::binary) << "\x1b[2J\x1b]0;pwned\x07\xff\xfe\x01garbage\n\x1b[31m,1,2\n";
    const CliResult r = runGapf("telemetry --input " + (dir_ / ("g" + ext)).string() + " --out " + (dir_ / "t.csv").string());
    EXPECT_EQ(r.exit_code, 2) << ext << "\n" << r.output;
    EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << ext << "\n" << r.output;
    EXPECT_EQ(r.output.find('\x07'), std::string::npos) << ext;
    EXPECT_EQ(r.output.find('\xff'), std::string::npos) << ext;
  }
}

TEST_F(Messages, AFolderOrAVideoWhereAFileWasExpectedIsNamed) {
  fs::create_directories(dir_ / "folder");
  const CliResult scenario = runGapf("plan --scenario " + (dir_ / "folder").string() + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(scenario.exit_code, 2) << scenario.output;
  EXPECT_NE(scenario.output.find("Is a directory"), std::string::npos) << scenario.output;
  EXPECT_EQ(scenario.output.find("unexpected end of input"), std::string::npos) << scenario.output;

  const CliResult folder = runGapf("telemetry --input " + (dir_ / "folder").string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  // A folder is read as a folder of photos (photo_metadata.hpp); one without any says so.
  EXPECT_NE(folder.output.find("no photos"), std::string::npos) << folder.output;

  std::ofstream(dir_ / "DJI_0001.MP4") << "not really a video";
  const CliResult video = runGapf("telemetry --input " + (dir_ / "DJI_0001.MP4").string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(video.exit_code, 2) << video.output;
  EXPECT_NE(video.output.find("a video, not a telemetry file"), std::string::npos) << video.output;
  EXPECT_NE(video.output.find("DJI_0001.SRT"), std::string::npos) << video.output;
  EXPECT_EQ(video.output.find("neither a frame nor an index"), std::string::npos) << video.output;
}

TEST_F(Messages, LibraryChatterStaysOffTheTerminal) {
  // A broken MP4: a valid-looking start (ftyp box), then garbage.
  std::ofstream(dir_ / "broken.mp4", std::ios::binary)
      << std::string("\x00\x00\x00\x18" "ftypmp42\x00\x00\x00\x00mp42isom", 24) << std::string(4096, '\x42');
  const CliResult r = runGapf("detect --model " + kModel.string() + " --input " + (dir_ / "broken.mp4").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("gapf: error: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[ERROR"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[ WARN"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("moov atom"), std::string::npos) << r.output;  // FFmpeg's own words
}

}  // namespace
