// A folder as a DJI drone writes it to its card (DCIM/100MEDIA): photos and videos side by side,
// each video with its own <stem>.SRT. The photos are one sequence with their own metadata, each
// video one more with its SRT; no video's SRT becomes the photos' telemetry, and an SRT whose
// video is gone is left aside when the photos carry their own GPS.
#include "dji_photo_writer.hpp"
#include "gapf/mapping/photo_metadata.hpp"
#include "gapf/pipeline/run.hpp"
#include "gapf_cli.hpp"
#include "sample_run.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf::testing;  // DjiPhotoSpec, writeDjiPhoto, kModel, runGapf, slurp

namespace {

const fs::path kSrt = fs::path(GAPF_TEST_DATA_DIR) / "dji-srt" / "mavic_air2.srt";

class DjiCard : public TempDirTest {
 protected:
  DjiCard() : TempDirTest("gapf-dji-card-") {}

  // Two nadir photos 5 s apart, 40 m above take-off.
  void writePhotos(const fs::path& dir) {
    fs::create_directories(dir);
    for (int i = 0; i < 2; ++i) {
      DjiPhotoSpec s;
      s.width = 320;
      s.height = 240;
      s.lat = 53.9 + 0.00005 * i;
      s.lon = 27.5;
      s.gps_alt = 140;
      s.datetime = "2020:01:01 10:00:0" + std::to_string(5 * i);
      s.focal_mm = 4.73;
      s.focal_35mm = 26;
      s.xmp = {{"RelativeAltitude", "+40.0"}, {"AbsoluteAltitude", "+140.0"}, {"GimbalYawDegree", "+0.0"},
               {"GimbalPitchDegree", "-90.0"}, {"GimbalRollDegree", "+0.0"}};
      writeDjiPhoto(dir / ("DJI_000" + std::to_string(i + 1) + ".JPG"), s);
    }
  }

  // `gapf run ARGS --out dir_/OUT`, which must finish (exit 0 or 1); path.json of `sequence`, and
  // the run's output in `output`.
  json runInto(const std::string& args, const std::string& out, const std::string& sequence, std::string& output) {
    const auto r = runGapf("run " + args + " --out " + (dir_ / out).string());
    output = r.output;
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
    return json::parse(slurp(dir_ / out / sequence / "path.json"));
  }

  // A short grey video, as a drone's MP4 would stand beside its SRT.
  static void writeVideo(const fs::path& file) {
    cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0, cv::Size(320, 180));
    ASSERT_TRUE(w.isOpened()) << "OpenCV cannot write " << file;
    for (int i = 0; i < 10; ++i) w.write(cv::Mat(180, 320, CV_8UC3, cv::Scalar(90, 110, 100)));
  }
};

}  // namespace

TEST_F(DjiCard, PhotosAndEachVideoAreSequencesOfTheirOwn) {
  const fs::path card = dir_ / "DCIM" / "100MEDIA";
  writePhotos(card);
  writeVideo(card / "DJI_0003.MP4");
  fs::copy_file(kSrt, card / "DJI_0003.SRT");

  const auto seqs = gapf::pipeline::discoverSequences(card);
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[0].name, "100MEDIA");
  EXPECT_EQ(seqs[0].frames_dir, card);
  EXPECT_TRUE(seqs[0].telemetry.empty()) << "the video's SRT is not the photos' telemetry: " << seqs[0].telemetry;
  EXPECT_EQ(seqs[1].name, "DJI_0003");
  EXPECT_EQ(seqs[1].video, card / "DJI_0003.MP4");
  EXPECT_EQ(seqs[1].telemetry, card / "DJI_0003.SRT");

  // The card's DCIM folder is a batch of its media folders.
  const fs::path second = dir_ / "DCIM" / "101MEDIA";
  writePhotos(second);
  const auto batch = gapf::pipeline::discoverSequences(dir_ / "DCIM");
  ASSERT_EQ(batch.size(), 3u);
  EXPECT_EQ(batch[2].name, "101MEDIA");

  // gapf run on the media folder: the photos get their own metadata as telemetry.
  const auto r = runGapf("run --input " + card.string() + " --model " + kModel.string() +
                         " --keyframes all --start 0,0,10 --goal 3,3,10 --out " + (dir_ / "out").string() + " --no-timings");
  EXPECT_NE(r.output.find("DJI_0003"), std::string::npos) << "the video is a sequence of the run:\n" << r.output;
  const json doc = json::parse(slurp(dir_ / "out" / "100MEDIA" / "path.json"));
  EXPECT_EQ(doc["telemetry"]["format"], "photo metadata") << doc["telemetry"];
  EXPECT_EQ(doc["telemetry"]["source"], card.string());
}

TEST_F(DjiCard, AnSrtWithoutItsVideoIsLeftAsideBesidePhotosWithGps) {
  const fs::path card = dir_ / "100MEDIA";
  writePhotos(card);
  fs::copy_file(kSrt, card / "DJI_0003.SRT");  // its video deleted
  const auto seqs = gapf::pipeline::discoverSequences(card);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].telemetry, card / "DJI_0003.SRT");
  EXPECT_TRUE(seqs[0].telemetry_is_orphan_srt);

  const std::string common = " --model " + kModel.string() + " --keyframes all --start 0,0,10 --goal 3,3,10 --no-timings";
  std::string output;
  const json doc = runInto("--input " + card.string() + common, "out", "100MEDIA", output);
  EXPECT_NE(output.find("DJI_0003.SRT is left aside"), std::string::npos) << output;
  EXPECT_EQ(doc["telemetry"]["format"], "photo metadata") << doc["telemetry"];

  // --telemetry names it: then it is used (and its 25 blocks are matched to the photos by number).
  const json forced = runInto("--input " + card.string() + " --telemetry " + (card / "DJI_0003.SRT").string() + " --altitude 40" + common,
                              "forced", "100MEDIA", output);
  EXPECT_EQ(output.find("left aside"), std::string::npos) << output;
  EXPECT_EQ(forced["telemetry"]["source"], (card / "DJI_0003.SRT").string()) << forced["telemetry"];
}

TEST_F(DjiCard, FramesWithoutGpsStillTakeTheSrtBesideThem) {
  // Frames extracted from a video (no EXIF) with the flight's SRT copied beside them.
  const fs::path frames = dir_ / "frames-of-a-flight";
  fs::create_directories(frames);
  for (int i = 0; i < 3; ++i) cv::imwrite((frames / ("f" + std::to_string(i) + ".jpg")).string(), cv::Mat(180, 320, CV_8UC3, cv::Scalar(90, 110, 100)));
  fs::copy_file(kSrt, frames / "flight.srt");
  const auto seqs = gapf::pipeline::discoverSequences(frames);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].telemetry, frames / "flight.srt");
  std::string output;
  const json doc = runInto("--input " + frames.string() + " --model " + kModel.string() +
                               " --hfov 60 --keyframes all --start 0,0,10 --goal 3,3,10 --no-timings",
                           "out", "frames-of-a-flight", output);
  EXPECT_EQ(output.find("left aside"), std::string::npos) << output;
  EXPECT_EQ(doc["telemetry"]["source"], (frames / "flight.srt").string()) << doc["telemetry"];
}

TEST_F(DjiCard, ARawTwinIsTheSameShotNotAPhotoOfItsOwn) {
  const fs::path card = dir_ / "100MEDIA";
  writePhotos(card);
  // JPEG + RAW mode: DJI_0001.DNG beside DJI_0001.JPG (here a copy: the twin is recognised by its
  // name before it is read). A RAW without a JPEG stays a photo.
  fs::copy_file(card / "DJI_0001.JPG", card / "DJI_0001.DNG");
  const auto track = gapf::mapping::loadPhotoFolder(card, {});
  ASSERT_EQ(track.poses().size(), 2u);
  EXPECT_EQ(track.poses()[0].frame, "DJI_0001.JPG");
  EXPECT_EQ(track.poses()[1].frame, "DJI_0002.JPG");
  ASSERT_EQ(track.info.files_skipped.size(), 1u);
  EXPECT_EQ(track.info.files_skipped[0].first, "DJI_0001.DNG");
  EXPECT_NE(track.info.files_skipped[0].second.find("RAW twin of DJI_0001.JPG"), std::string::npos);
  fs::rename(card / "DJI_0002.JPG", card / "DJI_0002.DNG");
  const auto lone = gapf::mapping::loadPhotoFolder(card, {});
  ASSERT_EQ(lone.poses().size(), 2u);
  EXPECT_EQ(lone.poses()[1].frame, "DJI_0002.DNG");
}

TEST_F(DjiCard, PhotosPosedFromElsewhereKeepTheirOwnCamera) {
  // Poses from a fixed --pose (as from a PPK pose file): the camera is still the photos' own.
  const fs::path card = dir_ / "100MEDIA";
  writePhotos(card);
  std::string output;
  const json doc = runInto("--input " + card.string() + " --model " + kModel.string() + " --pose 40,-90,0 --keyframes all" +
                               " --start 0,0,10 --goal 3,3,10 --quiet --no-timings",
                           "out", "100MEDIA", output);
  EXPECT_EQ(doc["telemetry"]["source"], "fixed pose");
  EXPECT_NEAR(doc["camera"]["fx"].get<double>(), 26.0 * 400.0 / std::hypot(36.0, 24.0), 1e-6);  // FC220, 320x240, 26 mm eq.
  EXPECT_NE(doc["cameras"][0]["source"].get<std::string>().find("FocalLengthIn35mmFilm"), std::string::npos) << doc["cameras"];
  // An image without metadata still needs --camera or --hfov.
  const fs::path plain = dir_ / "plain";
  fs::create_directories(plain);
  cv::imwrite((plain / "f0.jpg").string(), cv::Mat(180, 320, CV_8UC3, cv::Scalar(90, 110, 100)));
  const auto r2 = runGapf("run --input " + plain.string() + " --model " + kModel.string() + " --pose 40,-90,0" +
                          " --start 0,0,10 --goal 3,3,10 --out " + (dir_ / "out2").string() + " --quiet");
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
  EXPECT_NE(r2.output.find("--hfov"), std::string::npos) << r2.output;
}

TEST_F(DjiCard, ThermalImagesOfADualCameraAreLeftOutWithTheReason) {
  // An H20T / Mavic 3T shot: DJI_0001_W.JPG (wide, visible) and DJI_0001_T.JPG (thermal).
  const fs::path card = dir_ / "100MEDIA";
  writePhotos(card);
  for (const char* stem : {"DJI_0001", "DJI_0002"}) fs::rename(card / (std::string(stem) + ".JPG"), card / (std::string(stem) + "_W.JPG"));
  DjiPhotoSpec thermal;
  thermal.width = 320;
  thermal.height = 256;  // 640x512 sensors' aspect
  thermal.lat = 53.9;
  thermal.lon = 27.5;
  thermal.gps_alt = 140;
  thermal.datetime = "2020:01:01 10:00:00";
  thermal.focal_35mm = 40;
  thermal.xmp = {{"RelativeAltitude", "+40.0"}, {"GimbalYawDegree", "+0.0"}, {"GimbalPitchDegree", "-90.0"}, {"ImageSource", "InfraredCamera"}};
  writeDjiPhoto(card / "DJI_0001_T.JPG", thermal);

  const auto track = gapf::mapping::loadPhotoFolder(card, {});
  ASSERT_EQ(track.poses().size(), 2u);
  ASSERT_EQ(track.info.files_skipped.size(), 1u);
  EXPECT_EQ(track.info.files_skipped[0].first, "DJI_0001_T.JPG");
  std::string output;
  const json doc = runInto("--input " + card.string() + " --model " + kModel.string() + " --keyframes all --start 0,0,10 --goal 3,3,10" +
                               " --quiet --no-timings",
                           "out", "100MEDIA", output);
  EXPECT_EQ(doc["sequence"]["frames_used"], 2);
  ASSERT_EQ(doc["sequence"]["frames_skipped"], 1);
  EXPECT_NE(doc.dump().find("a thermal image"), std::string::npos) << doc["sequence"];

  // A folder of thermal images only: exit 2 naming the field.
  const fs::path only = dir_ / "thermal";
  fs::create_directories(only);
  writeDjiPhoto(only / "DJI_0001_T.JPG", thermal);
  const auto t = runGapf("telemetry --input " + only.string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(t.exit_code, 2) << t.output;
  EXPECT_NE(t.output.find("Xmp.drone-dji.ImageSource"), std::string::npos) << t.output;
}

TEST_F(DjiCard, FramesTakenFromTheVideoBesideThemKeepItsSrt) {
  // Frames without GPS beside the video they came from and its SRT, at the top or in frames/:
  // one sequence of the frames with that SRT (not a camera's folder), the video not run again.
  for (const bool in_frames_folder : {false, true}) {
    SCOPED_TRACE(in_frames_folder ? "frames/" : "top level");
    const fs::path flight = dir_ / (in_frames_folder ? "with-frames-folder" : "flight");
    const fs::path frames = in_frames_folder ? flight / "frames" : flight;
    fs::create_directories(frames);
    for (int i = 0; i < 3; ++i)
      cv::imwrite((frames / ("f" + std::to_string(i) + ".jpg")).string(), cv::Mat(180, 320, CV_8UC3, cv::Scalar(90, 110, 100)));
    writeVideo(flight / "flight.mp4");
    fs::copy_file(kSrt, flight / "flight.SRT");
    const auto seqs = gapf::pipeline::discoverSequences(flight);
    ASSERT_EQ(seqs.size(), 1u);
    EXPECT_EQ(seqs[0].frames_dir, frames);
    EXPECT_EQ(seqs[0].telemetry, flight / "flight.SRT");
    EXPECT_FALSE(seqs[0].telemetry_is_orphan_srt);
  }
}

TEST_F(DjiCard, DetectOnTheFolderTakesThePhotosThenEachVideosFrames) {
  // gapf detect on a camera's folder: every photo and every frame of every video, indices running
  // on across them, one record per frame; a video that cannot be opened is skipped with the reason.
  const fs::path card = dir_ / "DCIM" / "100MEDIA";
  writePhotos(card);
  writeVideo(card / "DJI_0003.MP4");
  fs::copy_file(kSrt, card / "DJI_0003.SRT");
  std::ofstream(card / "DJI_0004.MP4") << "not a video";
  const auto r = runGapf("detect --input " + card.string() + " --out " + (dir_ / "dets").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 1) << "one video is unreadable, so not every frame was processed: " << r.output;
  const json summary = json::parse(slurp(dir_ / "dets" / "summary.json"));
  ASSERT_EQ(summary["frames"].size(), 12u) << summary.dump();
  EXPECT_EQ(summary["frames"][0]["source"], (card / "DJI_0001.JPG").string());
  EXPECT_EQ(summary["frames"][2]["source"], (card / "DJI_0003.MP4").string());
  for (std::size_t i = 0; i < summary["frames"].size(); ++i) EXPECT_EQ(summary["frames"][i]["index"], i);
  EXPECT_EQ(summary["frames"][11]["video_frame"], 9);
  EXPECT_TRUE(fs::exists(dir_ / "dets" / "DJI_0003_000009.json"));
  ASSERT_EQ(summary["skipped"].size(), 1u) << summary.dump();
  EXPECT_EQ(summary["skipped"][0]["source"], (card / "DJI_0004.MP4").string());
}
