// A bare folder of DJI photos (no pose file) as `gapf telemetry` and `gapf run` take it: the
// photos' own metadata is the telemetry (mapping/photo_metadata.hpp). The 4 real photos of
// tests/data/real-dev/dji-photos against ExifTool's printed values; synthetic photos (exiv2) for a
// folder of two cameras, the exit-2 messages, and --pose / --camera overriding the metadata.
#include "dji_photo_writer.hpp"
#include "exiftool_reference.hpp"
#include "gapf_cli.hpp"
#include "mini_schema.hpp"
#include "sample_run.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;
using gapf::testing::DjiPhotoSpec;
using gapf::testing::kModel;
using gapf::testing::runGapf;
using gapf::testing::slurp;
using gapf::testing::writeDjiPhoto;

namespace {

const fs::path kPhotos = fs::path(GAPF_TEST_DATA_DIR) / "real-dev" / "dji-photos";
const fs::path kReference = fs::path(GAPF_TEST_DATA_DIR) / "real-dev" / "dji-photos.exiftool.txt";

class PhotoFolder : public gapf::testing::TempDirTest {
 protected:
  PhotoFolder() : TempDirTest("gapf-photo-folder-") {}
  // dir_/name holding one photo, DJI_0001.JPG, written from s.
  fs::path onePhotoFolder(const std::string& name, const DjiPhotoSpec& s) {
    const fs::path photos = dir_ / name;
    fs::create_directories(photos);
    writeDjiPhoto(photos / "DJI_0001.JPG", s);
    return photos;
  }
};

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

DjiPhotoSpec survey(double lat, double lon, const std::string& time, const std::string& model) {
  DjiPhotoSpec s = gapf::testing::mavicProPhoto(lat, lon, 140, time);
  s.width = 320;
  s.height = 240;
  s.model = model;
  s.xmp = {{"RelativeAltitude", "+40.0"}, {"AbsoluteAltitude", "+140.0"}, {"GimbalYawDegree", "+0.0"},
           {"GimbalPitchDegree", "-90.0"}, {"GimbalRollDegree", "+0.0"}};
  return s;
}

}  // namespace

TEST_F(PhotoFolder, TelemetryOfTheRealPhotosMatchesExiftool) {
  const auto ref = gapf::testing::readExiftoolReference(kReference);
  auto r = runGapf("telemetry --input " + kPhotos.string() + " --out " + (dir_ / "t.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("photo metadata"), std::string::npos) << r.output;
  std::stringstream csv(slurp(dir_ / "t.csv"));
  std::string line;
  std::getline(csv, line);
  const auto header = splitCsvLine(line);
  ASSERT_EQ(header[0], "frame");
  ASSERT_EQ(header[2], "lat");
  ASSERT_EQ(header[8], "yaw_deg");
  int rows = 0;
  while (std::getline(csv, line)) {
    const auto c = splitCsvLine(line);
    ASSERT_EQ(c.size(), header.size()) << line;
    SCOPED_TRACE(c[0]);
    const auto& tags = ref.at(c[0]);  // one row per photo, named by its file
    EXPECT_NEAR(std::stod(c[2]), std::stod(tags.at("Composite:GPSLatitude")), 1e-6);
    EXPECT_NEAR(std::stod(c[3]), std::stod(tags.at("Composite:GPSLongitude")), 1e-6);
    EXPECT_NEAR(std::stod(c[4]), std::stod(tags.at("XMP-drone-dji:RelativeAltitude")), 1e-3);
    EXPECT_NEAR(std::stod(c[8]), std::stod(tags.at("XMP-drone-dji:GimbalYawDegree")), 0.1);
    EXPECT_NEAR(std::stod(c[9]), std::stod(tags.at("XMP-drone-dji:GimbalPitchDegree")), 0.1);
    EXPECT_NEAR(std::stod(c[10]), std::stod(tags.at("XMP-drone-dji:GimbalRollDegree")), 0.1);
    ++rows;
  }
  EXPECT_EQ(rows, 4);

  r = runGapf("telemetry --input " + kPhotos.string() + " --out " + (dir_ / "t.geojson").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json g = json::parse(slurp(dir_ / "t.geojson"));
  ASSERT_EQ(g["features"].size(), 5u);
  EXPECT_EQ(g["features"][1]["properties"]["frame"], "DJI_0010.JPG");
  EXPECT_NEAR(g["features"][1]["geometry"]["coordinates"][1].get<double>(),
              std::stod(ref.at("DJI_0010.JPG").at("Composite:GPSLatitude")), 1e-9);
  r = runGapf("telemetry --input " + kPhotos.string() + " --out " + (dir_ / "t.kml").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(slurp(dir_ / "t.kml").find("<name>DJI_0022.JPG</name>"), std::string::npos);
}

TEST_F(PhotoFolder, RunOnTheBareRealFolderFinishesWithAClearStatus) {
  ASSERT_TRUE(fs::exists(kModel));
  const fs::path photos = dir_ / "dji-photos";
  fs::create_directories(photos);
  for (const auto& e : fs::directory_iterator(kPhotos))
    if (e.is_regular_file()) fs::copy_file(e.path(), photos / e.path().filename());  // not labels/
  // Start and goal 20 m above the ground under the first (nadir) photo, 99 m up.
  const auto r = runGapf("run --input " + photos.string() + " --model " + kModel.string() + " --start 0,-20,20 --goal 0,20,20 --out " +
                         (dir_ / "out").string() + " --quiet --no-timings");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.exit_code << "\n" << r.output;
  const json doc = json::parse(slurp(dir_ / "out" / "dji-photos" / "path.json"));
  const gapf::testing::MiniSchema schema(json::parse(slurp(fs::path(GAPF_SOURCE_DIR) / "pipeline/path.schema.json")));
  const auto errors = schema.validate(doc);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_FALSE(doc["status"].get<std::string>().empty());
  EXPECT_EQ(r.exit_code == 0, doc["status"] == "exact") << doc["status"] << " " << doc.value("message", "");
  const json& t = doc["telemetry"];
  EXPECT_EQ(t["format"], "photo metadata");
  EXPECT_EQ(t["source"], photos.string());
  ASSERT_EQ(t["photos"].size(), static_cast<std::size_t>(doc["sequence"]["frames_used"].get<int>()));
  EXPECT_GE(doc["sequence"]["frames_used"].get<int>(), 1);
  for (const auto& p : t["photos"]) {
    EXPECT_EQ(p["attitude"], "drone-dji:GimbalYawDegree/PitchDegree/RollDegree") << p;
    EXPECT_EQ(p["altitude"], "drone-dji:RelativeAltitude (above take-off)") << p;
    EXPECT_NE(p["camera"].get<std::string>().find("FocalLengthIn35mmFilm"), std::string::npos) << p;
  }
  EXPECT_EQ(t["angle_sources"]["heading"]["XMP gimbal"], doc["sequence"]["frames_used"]);
  EXPECT_EQ(doc["camera"]["width"], 4000);
  EXPECT_NEAR(doc["camera"]["fx"].get<double>(), 26.0 * 5000.0 / std::hypot(36.0, 24.0), 1e-6);
  EXPECT_NEAR(doc["home"]["lat"].get<double>(), 53.9190127777778, 1e-9);  // the first photo in time
  EXPECT_TRUE(fs::exists(dir_ / "out" / "dji-photos" / "track.csv"));
}

TEST_F(PhotoFolder, TwoCamerasInOneFolderKeepTheirOwn) {
  ASSERT_TRUE(fs::exists(kModel));
  const fs::path photos = onePhotoFolder("two", survey(53.9, 27.5, "2020:01:01 10:00:00", "FC220"));
  DjiPhotoSpec other = survey(53.90005, 27.5, "2020:01:01 10:00:05", "FC6310");
  other.width = 360;  // the FC6310's 3:2
  other.focal_mm = 8.8;
  other.focal_35mm = 24;
  writeDjiPhoto(photos / "DJI_0002.JPG", other);
  const auto r = runGapf("run --input " + photos.string() + " --model " + kModel.string() +
                         " --keyframes all --start 0,0,10 --goal 3,3,10 --out " + (dir_ / "out").string() + " --quiet --no-timings");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json doc = json::parse(slurp(dir_ / "out" / "two" / "path.json"));
  ASSERT_EQ(doc["cameras"].size(), 2u) << doc["cameras"];
  const double fx0 = doc["cameras"][0]["fx"], fx1 = doc["cameras"][1]["fx"];
  EXPECT_NEAR(fx0, 26.0 * 400.0 / std::hypot(36.0, 24.0), 1e-6);
  EXPECT_NEAR(fx1, 24.0 * std::hypot(360.0, 240.0) / std::hypot(36.0, 24.0), 1e-6);
  EXPECT_EQ(doc["cameras"][1]["width"], 360);

  // --camera overrides the metadata for every photo (here: the FC220 one; the other is skipped).
  const fs::path cam = dir_ / "camera.json";
  { std::ofstream(cam) << R"({"width": 320, "height": 240, "hfov_deg": 60})"; }
  const auto r2 = runGapf("run --input " + photos.string() + " --model " + kModel.string() + " --camera " + cam.string() +
                          " --keyframes all --start 0,0,10 --goal 3,3,10 --out " + (dir_ / "out2").string() + " --quiet --no-timings");
  ASSERT_TRUE(r2.exit_code == 0 || r2.exit_code == 1) << r2.output;
  const json doc2 = json::parse(slurp(dir_ / "out2" / "two" / "path.json"));
  ASSERT_EQ(doc2["cameras"].size(), 1u);
  EXPECT_EQ(doc2["sequence"]["frames_skipped"], 1);
  EXPECT_NEAR(doc2["camera"]["fx"].get<double>(), 160.0 / std::tan(30.0 * M_PI / 180.0), 1e-6);
}

TEST_F(PhotoFolder, BadPhotoFoldersExitTwoNamingFileAndField) {
  DjiPhotoSpec s = survey(53.9, 27.5, "2020:01:01 10:00:00", "FC220");
  s.xmp.erase("RelativeAltitude");
  s.xmp.erase("AbsoluteAltitude");
  const fs::path photos = onePhotoFolder("p", s);
  auto r = runGapf("telemetry --input " + photos.string() + " --out " + (dir_ / "t.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("DJI_0001.JPG"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--home LAT,LON,GROUND_ALT"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "t.csv"));
  r = runGapf("telemetry --input " + photos.string() + " --home 53.9,27.5,100 --out " + (dir_ / "t.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(slurp(dir_ / "t.csv").find(",40.000,"), std::string::npos);  // 140 m above sea level, ground at 100 m

  s = survey(53.9, 27.5, "2020:01:01 10:00:00", "FC220");
  s.xmp["GimbalYawDegree"] = "north";
  writeDjiPhoto(photos / "DJI_0001.JPG", s);
  r = runGapf("run --input " + photos.string() + " --model " + kModel.string() + " --start 0,0,10 --goal 3,3,10 --out " +
              (dir_ / "out").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("DJI_0001.JPG"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Xmp.drone-dji.GimbalYawDegree"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "p" / "path.json"));
}

TEST_F(PhotoFolder, PoseOverridesTheMetadata) {
  ASSERT_TRUE(fs::exists(kModel));
  const fs::path photos = onePhotoFolder("p", survey(53.9, 27.5, "2020:01:01 10:00:00", "FC220"));
  const auto r = runGapf("run --input " + photos.string() + " --model " + kModel.string() + " --pose 25,-90,0 --hfov 70" +
                         " --start 0,0,10 --goal 3,3,10 --out " + (dir_ / "out").string() + " --quiet --no-timings");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json doc = json::parse(slurp(dir_ / "out" / "p" / "path.json"));
  EXPECT_EQ(doc["telemetry"]["format"], "fixed pose");
  EXPECT_NEAR(doc["telemetry"]["camera_track_enu"][0][2].get<double>(), 25.0, 1e-9);
}
