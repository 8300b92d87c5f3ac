// Pose files (JSON lines, CSV) and the fixed pose: good files load, every error names the line.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

using namespace gapf;
using namespace gapf::mapping;

namespace {

std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

std::string jsonlError(const std::string& text) { return errorOf([&] { parsePoseFile(text, "poses.jsonl", false); }); }
std::string csvError(const std::string& text) { return errorOf([&] { parsePoseFile(text, "poses.csv", true); }); }

const std::string kGoodJsonl =
    R"({"frame": "000000.png", "t": 0.0, "enu": [0, 0, 30], "heading_deg": 90, "pitch_deg": -45, "roll_deg": 0})" "\n"
    R"({"frame": "000001.png", "t": 0.5, "enu": [2, 0, 30], "heading_deg": 90, "pitch_deg": -45, "roll_deg": 0})" "\n"
    "\n"
    R"({"frame": "000002.png", "t": 1.0, "enu": [4, 0, 31], "heading_deg": 90, "pitch_deg": -45, "roll_deg": 0, "extra": 1})" "\n";

}  // namespace

TEST(PoseFile, JsonLinesWithEnu) {
  const auto t = parsePoseFile(kGoodJsonl, "poses.jsonl", false);
  ASSERT_EQ(t.poses().size(), 3u);
  EXPECT_TRUE(t.hasTime());
  EXPECT_EQ(t.poses()[2].frame, "000002.png");
  EXPECT_EQ(t.poses()[2].source_line, 4);
  EXPECT_EQ(*t.poses()[2].p_W, Vec3(4, 0, 31));
  EXPECT_DOUBLE_EQ(t.poses()[1].heading_deg, 90);
  EXPECT_DOUBLE_EQ(t.poses()[1].pitch_deg, -45);
  // Matched by file name, with or without directories.
  ASSERT_TRUE(t.findFrame("/data/seq1/000001.png"));
  EXPECT_EQ(*t.findFrame("000001.png")->p_W, Vec3(2, 0, 30));
  EXPECT_FALSE(t.findFrame("000009.png"));
  const auto e = errorOf([&] { t.frame("000009.png"); });
  EXPECT_NE(e.find("poses.jsonl"), std::string::npos) << e;
  EXPECT_NE(e.find("000009.png"), std::string::npos) << e;
  // Interpolation in time.
  const auto mid = t.atTime(0.25);
  ASSERT_TRUE(mid);
  EXPECT_NEAR((*mid->p_W - Vec3(1, 0, 30)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(t.atTime(5.0));
}

TEST(PoseFile, CsvWithGeodeticPositions) {
  const std::string csv =
      "frame,t,lat,lon,rel_alt,heading_deg,pitch_deg\n"
      "a.jpg,0,47.0,8.0,30,0,-60\n"
      "b.jpg,1,47.0001,8.0,30,,-60\n";
  auto t = parsePoseFile(csv, "poses.csv", true);
  ASSERT_EQ(t.poses().size(), 2u);
  EXPECT_TRUE(t.poses()[0].heading_from_telemetry);
  EXPECT_FALSE(t.poses()[1].heading_from_telemetry);  // empty cell: missing
  t.resolve(geoFrameFor(t));
  EXPECT_NEAR(t.poses()[0].p_W->norm() - 30.0, 0.0, 1e-6);  // origin below the first pose
  EXPECT_NEAR(t.poses()[1].p_W->y(), 11.11, 0.02);
  // Heading of b.jpg from the direction of flight: due north.
  EXPECT_NEAR(std::remainder(t.poses()[1].heading_deg, 360.0), 0.0, 1e-6);
}

TEST(PoseFile, IndexInsteadOfFrameAndNoTime) {
  const auto t = parsePoseFile("index,x,y,z\n0,0,0,10\n1,1,0,10\n", "p.csv", true);
  EXPECT_FALSE(t.hasTime());
  ASSERT_TRUE(t.findIndex(1));
  EXPECT_EQ(*t.findIndex(1)->p_W, Vec3(1, 0, 10));
  EXPECT_FALSE(t.atTime(0.5));
  EXPECT_NE(errorOf([&] { t.videoFrame(0, 30); }).find("has no times"), std::string::npos);
}

TEST(PoseFile, JsonErrorsNameTheLine) {
  auto e = jsonlError(R"({"frame": "a.png", "t": 0, "enu": [0, 0, 30]})" "\n" R"({"t": 1, "enu": [0, 0, 30]})" "\n");
  EXPECT_NE(e.find("poses.jsonl:2: missing \"frame\""), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 0, "enu": [0, 0, 30]})" "\n" R"({"frame": "b.png", "t": NaN, "enu": [0, 0, 30]})" "\n");
  EXPECT_NE(e.find("poses.jsonl:2: invalid JSON"), std::string::npos) << e;

  e = jsonlError("\n\n" R"({"frame": "a.png", "t": 0, "enu": [0, "x", 30]})" "\n");
  EXPECT_NE(e.find("poses.jsonl:3: \"enu\"[1] must be a finite number"), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": "soon", "enu": [0, 0, 30]})");
  EXPECT_NE(e.find("poses.jsonl:1: \"t\" must be a number"), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 0})");
  EXPECT_NE(e.find("poses.jsonl:1: missing position"), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 0, "lat": 47, "lon": 8})");
  EXPECT_NE(e.find("poses.jsonl:1: missing \"rel_alt\""), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 0, "enu": [0, 0, 30]})" "\n" R"({"frame": "a.png", "t": 1, "enu": [0, 0, 30]})");
  EXPECT_NE(e.find("poses.jsonl:2: frame \"a.png\" already given on line 1"), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 2, "enu": [0, 0, 30]})" "\n" R"({"frame": "b.png", "t": 1, "enu": [0, 0, 30]})");
  EXPECT_NE(e.find("poses.jsonl:2: \"t\""), std::string::npos) << e;

  e = jsonlError(R"({"frame": "a.png", "t": 0, "enu": [0, 0, 30], "pitch_deg": -120})");
  EXPECT_NE(e.find("poses.jsonl:1: \"pitch_deg\" out of range"), std::string::npos) << e;

  e = jsonlError("");
  EXPECT_NE(e.find("no poses"), std::string::npos) << e;
}

TEST(PoseFile, CsvErrorsNameTheLine) {
  auto e = csvError("frame,t,x,y,z\na.png,0,0,0,30\n,1,0,0,30\n");
  EXPECT_NE(e.find("poses.csv:3: missing \"frame\""), std::string::npos) << e;

  e = csvError("frame,t,x,y,z\na.png,0,0,0,30\nb.png,nan,0,0,30\n");
  EXPECT_NE(e.find("poses.csv:3: \"t\" is not a finite number: \"nan\""), std::string::npos) << e;

  e = csvError("frame,t,x,y,z\na.png,0,0,0,30\nb.png,1,0,1.2.3,30\n");
  EXPECT_NE(e.find("poses.csv:3: \"y\" is not a finite number: \"1.2.3\""), std::string::npos) << e;

  e = csvError("frame,t,x,y,z\na.png,0,0,0\n");
  EXPECT_NE(e.find("poses.csv:2: has 4 cells, the header has 5"), std::string::npos) << e;

  e = csvError("frame,t,x,y\na.png,0,0,0\n");
  EXPECT_NE(e.find("poses.csv:1: header needs all of the columns x, y, z"), std::string::npos) << e;

  e = csvError("t,x,y,z\n0,0,0,30\n");
  EXPECT_NE(e.find("poses.csv:1: header has neither a \"frame\" nor an \"index\" column"), std::string::npos) << e;

  e = csvError("frame,t,lat,lon\na,0,1,2\n");
  EXPECT_NE(e.find("poses.csv:1: header needs the columns lat, lon and rel_alt"), std::string::npos) << e;

  e = csvError("index,x,y,z\n-3,0,0,1\n");
  EXPECT_NE(e.find("poses.csv:2: \"index\" must be a non-negative integer"), std::string::npos) << e;
}

TEST(PoseFile, LoadsFromDiskByExtensionOrContent) {
  const auto dir = std::filesystem::path(GAPF_BINARY_DIR) / "test-mapping-posefile";
  writeFileAtomically(dir / "poses.jsonl", kGoodJsonl);
  writeFileAtomically(dir / "poses.txt", kGoodJsonl);  // content starts with '{'
  writeFileAtomically(dir / "poses.csv", "frame,x,y,z\na.png,0,0,5\n");
  EXPECT_EQ(loadPoseFile(dir / "poses.jsonl").poses().size(), 3u);
  EXPECT_EQ(loadPoseFile(dir / "poses.txt").poses().size(), 3u);
  EXPECT_EQ(loadPoseFile(dir / "poses.csv").poses().size(), 1u);
  const auto e = errorOf([&] { loadPoseFile(dir / "missing.jsonl"); });
  EXPECT_NE(e.find("missing.jsonl"), std::string::npos) << e;
}

TEST(FixedPose, EveryFrameGetsThePose) {
  FixedPose f;
  f.altitude_m = 42;
  f.pitch_deg = -60;
  f.heading_deg = 135;
  auto t = TelemetryTrack::fixed(f);
  t.resolve(std::nullopt);
  const auto p = t.frame("IMG_0001.JPG");
  EXPECT_EQ(p.frame, "IMG_0001.JPG");
  EXPECT_EQ(*p.p_W, Vec3(0, 0, 42));
  EXPECT_DOUBLE_EQ(p.heading_deg, 135);
  EXPECT_DOUBLE_EQ(p.pitch_deg, -60);
  EXPECT_TRUE(t.videoFrame(100, 25).p_W);
  EXPECT_TRUE(cameraPoseOf(p).isApprox(cameraPose(Vec3(0, 0, 42), 135, -60, 0)));
  f.altitude_m = -1;
  EXPECT_NE(errorOf([&] { TelemetryTrack::fixed(f); }).find("altitude"), std::string::npos);
  f.altitude_m = 10;
  f.pitch_deg = -95;
  EXPECT_NE(errorOf([&] { TelemetryTrack::fixed(f); }).find("pitch"), std::string::npos);
}

TEST(PoseFile, SceneRendererLinesAndAbsoluteAltitudes) {
  // tools/scene writes enu plus lat/lon/alt (absolute, ellipsoidal) and rel_alt: enu wins.
  const std::string scene =
      R"({"frame":"frame_0000.jpg","t":0.0,"enu":[-40.5,-39.9,30.0],"heading_deg":45.0,"pitch_deg":-70.0,"roll_deg":0.0,"lat":47.397382,"lon":8.545057,"alt":518.0,"rel_alt":30.0})" "\n";
  const auto t = parsePoseFile(scene, "poses.jsonl", false);
  EXPECT_EQ(*t.poses()[0].p_W, Vec3(-40.5, -39.9, 30.0));
  EXPECT_TRUE(t.poses()[0].geodetic == std::nullopt);
  // Without enu: rel_alt is preferred; "alt" alone is absolute and needs the ground's altitude.
  auto rel = parsePoseFile(R"({"frame":"a","lat":47.0,"lon":8.0,"alt":518.0,"rel_alt":30.0})", "p.jsonl", false);
  EXPECT_EQ(rel.poses()[0].geodetic->alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_DOUBLE_EQ(rel.poses()[0].geodetic->alt_m, 30.0);
  auto abs = parsePoseFile(R"({"frame":"a","lat":47.0,"lon":8.0,"alt":518.0})", "p.jsonl", false);
  EXPECT_EQ(abs.poses()[0].geodetic->alt_ref, AltitudeRef::Absolute);
  abs.resolve(geoFrameFor(abs, HomePoint{47.0, 8.0, 488.0}));
  EXPECT_NEAR(abs.poses()[0].p_W->z(), 30.0, 1e-6);
  EXPECT_NE(jsonlError(R"({"frame":"a","lat":47.0,"lon":8.0,"alt":518.0,"abs_alt":518.0})").find("not both"),
            std::string::npos);
}

TEST(CommandLine, FixedPoseAndHomePoint) {
  const auto f = parseFixedPose("40,-60,135");
  EXPECT_DOUBLE_EQ(f.altitude_m, 40);
  EXPECT_DOUBLE_EQ(f.pitch_deg, -60);
  EXPECT_DOUBLE_EQ(f.heading_deg, 135);
  EXPECT_DOUBLE_EQ(parseFixedPose("40, -60, 135, 2").roll_deg, 2);
  EXPECT_DOUBLE_EQ(parseFixedPose("40,-60").pitch_deg, -60);  // ALT[,PITCH[,HEADING[,ROLL]]]
  EXPECT_DOUBLE_EQ(parseFixedPose("40").pitch_deg, FixedPose{}.pitch_deg);
  EXPECT_NE(errorOf([] { parseFixedPose("40,-60,0,0,1"); }).find("--pose: expected ALT[,PITCH"), std::string::npos);
  EXPECT_NE(errorOf([] { parseFixedPose("40,-60,400"); }).find("--pose: heading"), std::string::npos);
  EXPECT_NE(errorOf([] { parseFixedPose("2e6"); }).find("out of range"), std::string::npos);
  EXPECT_NE(errorOf([] { parseFixedPose("40,down,0"); }).find("\"down\" is not a number"), std::string::npos);
  EXPECT_NE(errorOf([] { parseFixedPose("40,-100,0"); }).find("pitch"), std::string::npos);
  const auto h = parseHomePoint("47.397742,8.545594,488.0");
  EXPECT_DOUBLE_EQ(h.lat_deg, 47.397742);
  ASSERT_TRUE(h.ground_abs_alt_m);
  EXPECT_DOUBLE_EQ(*h.ground_abs_alt_m, 488.0);
  EXPECT_FALSE(parseHomePoint("47,8").ground_abs_alt_m);
  EXPECT_NE(errorOf([] { parseHomePoint("95,8"); }).find("out of range"), std::string::npos);
}
