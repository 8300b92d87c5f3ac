// Reading ahead (read_ahead.hpp, frame_source.hpp): whatever the depth, the caller gets frame for
// frame what reading in its own loop gives (passes, decodes, unreadable frames, the end, the
// source's exception at its frame), also when a frame the reader assumed used is not (a failed
// detection: rewind and restart); the source is always called in order; the reader holds at most
// `depth` decoded frames; a caller that stops early joins the reader. A video rewound to a frame
// decodes it as reading straight through does. And gapf run writes the same files, byte for byte,
// with --read-ahead 0 and 2, on an image folder with failing frames and on a video.
#include "frame_source.hpp"
#include "gapf/pipeline/read_ahead.hpp"
#include "gapf_cli.hpp"
#include "sample_run.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <atomic>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using gapf::pipeline::ReadAhead;
using gapf::pipeline::SequentialFrames;

namespace {

// A video-like source: frames only in order (a call out of order is recorded), pixels 1000 + i,
// some frames unreadable, an exception at one frame, a known or unknown end.
class FakeVideo : public SequentialFrames<int> {
 public:
  int frames = 40;             // the end (has() is true up to it only when length_known)
  bool length_known = true;
  std::set<int> unreadable;
  int throw_at = -1;
  std::atomic<int> calls{0}, decodes{0}, rewinds{0};
  std::atomic<bool> out_of_order{false};

  bool has(int i) const override { return !length_known || i < frames; }
  bool pass(int i) override { return step(i); }
  bool decode(int i, int& px, std::string& why) override {
    ++decodes;
    if (!step(i)) return false;
    if (unreadable.count(i)) {
      px = 0;
      why = "unreadable " + std::to_string(i);
    } else {
      px = 1000 + i;
    }
    return true;
  }
  void rewind(int i) override {
    ++rewinds;
    if (i > pos_) out_of_order = true;  // forward is not a rewind
    pos_ = i;
  }

 private:
  bool step(int i) {
    ++calls;
    if (i != pos_) out_of_order = true;
    pos_ = i + 1;
    if (i == throw_at) throw std::runtime_error("source fails at " + std::to_string(i));
    return i < frames;
  }
  int pos_ = 0;
};

// The keyframe state of the fake rule: a frame is wanted 3 frames after the last used one, so
// which frames are wanted depends on which were used (as under --keyframes auto).
struct Keys {
  int last = -100;
};
bool wanted(int i, const Keys& k) { return i - k.last >= 3; }

struct Seen {
  std::vector<std::string> log;  // what the caller saw, frame by frame
  int restarts = 0;
};

// gapf run's loop (run.cpp, detectAndLift) in small: pass or decode as the state says, skip an
// unreadable frame, assume the frame used before "detecting" it, and use it unless its detection
// fails. stop_at: the caller throws there.
Seen consume(FakeVideo& src, std::size_t depth, bool by_outcome, const std::set<int>& detection_fails, int stop_at = -1,
            std::atomic<int>* taken = nullptr) {
  Seen run;
  Keys keys;
  auto wants = by_outcome ? ReadAhead<int, Keys>::Wanted(wanted) : [](int i, const Keys&) { return i % 3 == 0; };
  ReadAhead<int, Keys> ahead(src, depth, wants, keys, by_outcome);
  for (int i = 0;; ++i) {
    if (!src.has(i)) break;
    if (i == stop_at) throw std::runtime_error("the caller stops");
    if (!wants(i, keys)) {
      if (!ahead.take(i, false, keys).more) {
        run.log.push_back(std::to_string(i) + " end");
        break;
      }
      run.log.push_back(std::to_string(i) + " passed");
      continue;
    }
    auto f = ahead.take(i, true, keys);
    if (taken) ++*taken;
    if (!f.more) {
      run.log.push_back(std::to_string(i) + " end");
      break;
    }
    if (f.pixels == 0) {
      run.log.push_back(std::to_string(i) + " skipped: " + f.why);
      continue;
    }
    Keys if_used = keys;
    if_used.last = i;
    ahead.assume(i, if_used);
    if (detection_fails.count(i)) {
      run.log.push_back(std::to_string(i) + " detection failed");
      continue;
    }
    keys = if_used;
    run.log.push_back(std::to_string(i) + " used " + std::to_string(f.pixels));
  }
  run.restarts = ahead.restarts();
  return run;
}

}  // namespace

TEST(ReadAhead, GivesWhatReadingInTheLoopGivesAtEveryDepth) {
  for (const bool by_outcome : {true, false}) {
    FakeVideo direct;
    const Seen want = consume(direct, 0, by_outcome, {});
    EXPECT_FALSE(direct.out_of_order);
    EXPECT_EQ(want.log.size(), 40u);
    for (const std::size_t depth : {1u, 2u, 5u}) {
      FakeVideo src;
      const Seen got = consume(src, depth, by_outcome, {});
      EXPECT_EQ(got.log, want.log) << "depth " << depth;
      EXPECT_FALSE(src.out_of_order) << "depth " << depth;
      EXPECT_EQ(got.restarts, 0) << "depth " << depth;
      EXPECT_EQ(src.decodes.load(), direct.decodes.load()) << "depth " << depth;  // nothing decoded in vain
    }
  }
}

TEST(ReadAhead, AnUnreadableFrameInTheMiddleIsSkippedInItsPlace) {
  FakeVideo direct;
  direct.unreadable = {3, 4, 10};
  const Seen want = consume(direct, 0, true, {});
  ASSERT_NE(std::find(want.log.begin(), want.log.end(), "4 skipped: unreadable 4"), want.log.end());
  for (const std::size_t depth : {1u, 2u}) {
    FakeVideo src;
    src.unreadable = direct.unreadable;
    const Seen got = consume(src, depth, true, {});
    EXPECT_EQ(got.log, want.log) << "depth " << depth;
    EXPECT_FALSE(src.out_of_order);
    EXPECT_EQ(got.restarts, 0);  // known before the forward pass: the reader never assumed it used
  }
}

TEST(ReadAhead, AFrameAssumedUsedButNotRewindsAndGivesTheSameFrames) {
  // Frame 3's detection fails: the reader planned 4 and 5 as passed (3 used), the caller wants 4.
  FakeVideo direct;
  const Seen want = consume(direct, 0, true, {3, 9, 10});
  ASSERT_NE(std::find(want.log.begin(), want.log.end(), "4 used 1004"), want.log.end());
  for (const std::size_t depth : {1u, 2u, 4u}) {
    FakeVideo src;
    const Seen got = consume(src, depth, true, {3, 9, 10});
    EXPECT_EQ(got.log, want.log) << "depth " << depth;
    EXPECT_GT(got.restarts, 0) << "depth " << depth;
    EXPECT_EQ(src.rewinds.load(), got.restarts);
    EXPECT_FALSE(src.out_of_order) << "depth " << depth;
  }
}

TEST(ReadAhead, TheSourcesErrorSurfacesAtItsFrame) {
  for (const int at : {0, 5, 6}) {  // a decoded frame and a passed one
    FakeVideo direct;
    direct.throw_at = at;
    EXPECT_THROW(consume(direct, 0, true, {}), std::runtime_error);
    const int calls = direct.calls.load();
    FakeVideo src;
    src.throw_at = at;
    try {
      consume(src, 2, true, {});
      ADD_FAILURE() << "no exception at " << at;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "source fails at " + std::to_string(at));
    }
    EXPECT_EQ(src.calls.load(), calls) << "the reader stops at the failing frame";
  }
}

TEST(ReadAhead, TheEndOfAStreamOfUnknownLength) {
  FakeVideo direct;
  direct.length_known = false;
  const Seen want = consume(direct, 0, true, {});
  ASSERT_FALSE(want.log.empty());
  EXPECT_NE(want.log.back().find(" end"), std::string::npos);
  FakeVideo src;
  src.length_known = false;
  EXPECT_EQ(consume(src, 2, true, {}).log, want.log);
}

TEST(ReadAhead, ACallerThatStopsEarlyJoinsTheReader) {
  for (const bool by_outcome : {true, false}) {
    FakeVideo src;
    src.length_known = false;
    src.frames = 1 << 30;
    EXPECT_THROW(consume(src, 2, by_outcome, {}, 10), std::runtime_error);
    // Joined: nothing reads any more, and it read no further than its bounds allow.
    // Joined (a reader left running would touch src after this scope), and no further ahead than
    // its bounds: the next keyframe (by outcome), or two decoded frames beyond the caller's.
    EXPECT_LT(src.calls.load(), 10 + 3 * 3 + 1);
  }
}

TEST(ReadAhead, HoldsAtMostDepthDecodedFrames) {
  // Every third frame decoded, by index: the reader runs ahead as far as its bound lets it.
  for (const std::size_t depth : {1u, 3u}) {
    struct Counting : FakeVideo {
      std::atomic<int>* taken = nullptr;
      std::atomic<int> worst{0};
      bool decode(int i, int& px, std::string& why) override {
        worst = std::max(worst.load(), decodes.load() + 1 - taken->load());
        return FakeVideo::decode(i, px, why);
      }
    } src;
    std::atomic<int> taken{0};
    src.taken = &taken;
    src.frames = 300;
    consume(src, depth, false, {}, -1, &taken);
    // depth queued, plus the one the caller holds but has not counted yet.
    EXPECT_LE(src.worst.load(), static_cast<int>(depth) + 1) << "depth " << depth;
  }
}

class VideoRewind : public gapf::testing::TempDirTest {
 protected:
  VideoRewind() : TempDirTest("gapf-read-ahead-") {}
};

TEST_F(VideoRewind, ARewoundVideoDecodesTheFramesReadingStraightThroughGives) {
  // A small MJPG AVI (OpenCV's own writer) whose frames all differ.
  const fs::path video = dir_ / "v.avi";
  {
    cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 12; ++i) {
      cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10 * i, 255 - 10 * i, 128));
      cv::putText(img, std::to_string(i), {8, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(255, 255, 255), 2);
      w.write(img);
    }
  }
  gapf::pipeline::SequenceInput in;
  in.name = "v";
  in.video = video;
  gapf::pipeline::FrameSource straight(in);
  ASSERT_EQ(straight.total(), 12);
  std::vector<cv::Mat> want;
  for (int i = 0; i < 12; ++i) {
    cv::Mat bgr;
    std::string why;
    ASSERT_TRUE(straight.decode(i, bgr, why));
    ASSERT_FALSE(bgr.empty()) << why;
    want.push_back(bgr);
  }
  std::string why;
  cv::Mat none;
  EXPECT_FALSE(straight.decode(12, none, why));

  // Passed to 7, decoded 7 and 8, rewound to 5: 5.. as before.
  gapf::pipeline::FrameSource src(in);
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(src.pass(i));
  for (int i = 7; i < 9; ++i) {
    cv::Mat bgr;
    ASSERT_TRUE(src.decode(i, bgr, why));
    EXPECT_EQ(cv::norm(bgr, want[static_cast<size_t>(i)], cv::NORM_INF), 0.0) << "frame " << i;
  }
  src.rewind(5);
  for (int i = 5; i < 12; ++i) {
    cv::Mat bgr;
    ASSERT_TRUE(src.decode(i, bgr, why));
    ASSERT_FALSE(bgr.empty());
    EXPECT_EQ(cv::norm(bgr, want[static_cast<size_t>(i)], cv::NORM_INF), 0.0) << "frame " << i << " after the rewind";
  }
  EXPECT_NE(cv::norm(want[5], want[6], cv::NORM_INF), 0.0);  // the frames do differ
}

// gapf run with and without reading ahead: the same files, byte for byte (--no-timings), with
// keyframes chosen by outcome (auto at 3 m: every other frame of the sample, 2 m apart).
class RunReadAhead : public gapf::testing::SampleRunTest {
 protected:
  RunReadAhead() : SampleRunTest("gapf-run-read-ahead-") {}
  void expectSameOutputs(const fs::path& input, const std::string& seq) {
    for (const char* depth : {"0", "2"}) {
      const auto r = gapf::testing::runGapf("run --input " + input.string() + " --model " + gapf::testing::kModel.string() +
                                            " --mission " + gapf::testing::kMission.string() + " --out " +
                                            (dir_ / ("out-" + std::string(depth))).string() +
                                            " --keyframes auto:3,10,0.5 --no-timings --quiet --allow-unobserved --read-ahead " + depth);
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    for (const char* file : {"path.json", "obstacles.json", "map.bt", "track.csv", "track.geojson"}) {
      const std::string off = gapf::testing::slurp(dir_ / "out-0" / seq / file);
      ASSERT_FALSE(off.empty()) << file;
      EXPECT_TRUE(off == gapf::testing::slurp(dir_ / "out-2" / seq / file)) << file << " differs with --read-ahead 2";
    }
  }
};

TEST_F(RunReadAhead, AnImageFolderWithFailingFramesGivesTheSameFiles) {
  const fs::path seq = gapf::testing::cutSample(dir_ / "in/folder", 0, 12);
  // Frame 4, a keyframe, truncated (its successor becomes one); 7 not an image; a symlink loop.
  const std::string jpeg = gapf::testing::slurp(seq / "frames/frame_0004.jpg");
  std::ofstream(seq / "frames/frame_0004.jpg", std::ios::binary | std::ios::trunc) << jpeg.substr(0, jpeg.size() / 2);
  std::ofstream(seq / "frames/frame_0007.jpg", std::ios::binary | std::ios::trunc) << "not an image";
  fs::create_symlink("frame_0005a.jpg", seq / "frames/frame_0005a.jpg");
  expectSameOutputs(seq, "folder");
  const nlohmann::json path = gapf::testing::readJson(dir_ / "out-2/folder/path.json");
  const auto& skipped = path["sequence"]["skipped"];
  ASSERT_EQ(skipped.size(), 3u) << skipped;
  EXPECT_EQ(skipped[0]["frame"], "frame_0004.jpg");
  EXPECT_EQ(skipped[1]["frame"], "frame_0005a.jpg");
  EXPECT_EQ(skipped[2]["frame"], "frame_0007.jpg");
  EXPECT_NE(skipped[0]["reason"].get<std::string>().find("truncated JPEG"), std::string::npos) << skipped;
  // By index (5a is index 6): 0 and 2 used; 4 truncated, so 5 (judged against 2); 6 the loop (no
  // pose: always read); 8 (frame_0007) not an image, so 9 (frame_0008); then 11.
  EXPECT_EQ(path["sequence"]["keyframes"]["frames"], nlohmann::json::parse("[0, 2, 5, 9, 11]")) << path["sequence"]["keyframes"];
}

TEST_F(RunReadAhead, AVideoGivesTheSameFiles) {
  // The sample's first 12 frames as an MJPG AVI (2 frames/s, the SRT's rate) with its SRT.
  const fs::path in = dir_ / "in";
  fs::create_directories(in);
  {
    cv::VideoWriter w((in / "flight.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 2.0, cv::Size(960, 540));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 12; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.jpg", i);
      const cv::Mat img = cv::imread((gapf::testing::kSample / "frames" / name).string());
      ASSERT_EQ(img.size(), cv::Size(960, 540));
      w.write(img);
    }
  }
  fs::copy_file(gapf::testing::kSample / "telemetry.srt", in / "flight.srt");
  fs::copy_file(gapf::testing::kSample / "camera.json", in / "camera.json");
  expectSameOutputs(in / "flight.avi", "flight");
  const nlohmann::json path = gapf::testing::readJson(dir_ / "out-2/flight/path.json");
  EXPECT_EQ(path["sequence"]["frames_total"], 12);
  EXPECT_EQ(path["sequence"]["keyframes"]["frames"], nlohmann::json::parse("[0, 2, 4, 6, 8, 10]")) << path["sequence"]["keyframes"];
}
