// mapping/photo_metadata: the pose and camera of DJI photos from their own metadata (exiv2).
// The 4 real photos against ExifTool's printed values; the camera rotation from yaw, pitch, roll
// against an independent composition (DJI's NED yaw-pitch-roll); and small JPEGs with XMP or
// MakerNotes written by exiv2 in the test for the fallbacks and the bad inputs.
#include "gapf/mapping/photo_metadata.hpp"

#include "dji_photo_writer.hpp"
#include "error_of.hpp"
#include "exiftool_reference.hpp"
#include "gapf/common/input_error.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace fs = std::filesystem;
using namespace gapf;
using namespace gapf::mapping;
using gapf::testing::DjiPhotoSpec;
using gapf::testing::writeDjiPhoto;

namespace {

const fs::path kPhotos = fs::path(GAPF_TEST_DATA_DIR) / "real-dev" / "dji-photos";
const fs::path kReference = fs::path(GAPF_TEST_DATA_DIR) / "real-dev" / "dji-photos.exiftool.txt";

double num(const std::string& s) { return std::stod(s); }

std::string inputError(const std::function<void()>& f) { return gapf::testing::errorOf<InputError>(f); }

class PhotoFiles : public gapf::testing::TempDirTest {
 protected:
  PhotoFiles() : TempDirTest("gapf-photos-") {}
  // A DJI photo as a recent model writes it: GPS, XMP attitude and altitudes, time.
  static DjiPhotoSpec xmpPhoto(double lat, double lon, const std::string& time, double yaw, double pitch, double roll) {
    DjiPhotoSpec s = gapf::testing::mavicProPhoto(lat, lon, 336.7, time);
    s.xmp = {{"RelativeAltitude", "+98.90"},
             {"AbsoluteAltitude", "+336.66"},
             {"GimbalYawDegree", std::to_string(yaw)},
             {"GimbalPitchDegree", std::to_string(pitch)},
             {"GimbalRollDegree", std::to_string(roll)},
             {"FlightYawDegree", "+10.0"},
             {"FlightPitchDegree", "+3.0"},
             {"FlightRollDegree", "-1.0"}};
    return s;
  }
};

// DJI's attitude: Euler angles yaw (about down), pitch (about the new right axis), roll (about the
// new forward axis = the optical axis) of the body frame FRD in NED; then ENU and the OpenCV
// camera (x right, y down, z forward). Written from that definition alone, not from camera.cpp.
Eigen::Matrix3d djiRotation(double yaw, double pitch, double roll) {
  const double d = M_PI / 180.0;
  auto Rz = [](double a) { Eigen::Matrix3d r; r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1; return r; };
  auto Ry = [](double a) { Eigen::Matrix3d r; r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a); return r; };
  auto Rx = [](double a) { Eigen::Matrix3d r; r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a); return r; };
  const Eigen::Matrix3d R_ned_frd = Rz(yaw * d) * Ry(pitch * d) * Rx(roll * d);
  Eigen::Matrix3d R_enu_ned;
  R_enu_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  Eigen::Matrix3d R_frd_cam;  // columns: the camera's x (right), y (down), z (forward) in FRD
  R_frd_cam << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  return R_enu_ned * R_ned_frd * R_frd_cam;
}

// Where the image corners of a camera at 100 m meet the ground, in W.
std::vector<Eigen::Vector2d> footprint(const Eigen::Matrix3d& R_W_C, const CameraIntrinsics& k) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(k.width, 0), Eigen::Vector2d(k.width, k.height), Eigen::Vector2d(0, k.height)}) {
    const Vec3 ray = R_W_C * k.ray(px);
    const double s = -100.0 / ray.z();
    out.push_back((Vec3(0, 0, 100) + s * ray).head<2>());
  }
  return out;
}

}  // namespace

TEST(PhotoMetadata, RealDjiPhotosMatchExiftool) {
  const auto ref = gapf::testing::readExiftoolReference(kReference);
  ASSERT_EQ(ref.size(), 4u);
  for (const auto& [name, tags] : ref) {
    SCOPED_TRACE(name);
    const PhotoMetadata m = readPhotoMetadata(kPhotos / name);
    EXPECT_EQ(m.make, "DJI");
    EXPECT_EQ(m.model, tags.at("IFD0:Model"));
    EXPECT_EQ(m.width, std::stoi(tags.at("File:ImageWidth")));
    EXPECT_EQ(m.height, std::stoi(tags.at("File:ImageHeight")));
    ASSERT_TRUE(m.lat_deg && m.lon_deg && m.gps_alt_m);
    EXPECT_NEAR(*m.lat_deg, num(tags.at("Composite:GPSLatitude")), 1e-9);
    EXPECT_NEAR(*m.lon_deg, num(tags.at("Composite:GPSLongitude")), 1e-9);
    EXPECT_NEAR(*m.gps_alt_m, num(tags.at("GPS:GPSAltitude")), 1e-3);
    ASSERT_TRUE(m.relative_alt_m && m.absolute_alt_m);
    EXPECT_NEAR(*m.relative_alt_m, num(tags.at("XMP-drone-dji:RelativeAltitude")), 1e-9);
    EXPECT_NEAR(*m.absolute_alt_m, num(tags.at("XMP-drone-dji:AbsoluteAltitude")), 1e-9);
    ASSERT_TRUE(m.gimbal_yaw_deg && m.gimbal_pitch_deg && m.gimbal_roll_deg);
    EXPECT_NEAR(*m.gimbal_yaw_deg, num(tags.at("XMP-drone-dji:GimbalYawDegree")), 1e-9);
    EXPECT_NEAR(*m.gimbal_pitch_deg, num(tags.at("XMP-drone-dji:GimbalPitchDegree")), 1e-9);
    EXPECT_NEAR(*m.gimbal_roll_deg, num(tags.at("XMP-drone-dji:GimbalRollDegree")), 1e-9);
    EXPECT_NEAR(*m.flight_yaw_deg, num(tags.at("XMP-drone-dji:FlightYawDegree")), 1e-9);
    EXPECT_NEAR(*m.flight_pitch_deg, num(tags.at("XMP-drone-dji:FlightPitchDegree")), 1e-9);
    EXPECT_NEAR(*m.flight_roll_deg, num(tags.at("XMP-drone-dji:FlightRollDegree")), 1e-9);
    // The MakerNotes (exiv2 0.27 keeps them raw; decoded through exiv2's TIFF reader).
    ASSERT_TRUE(m.mn_camera_yaw_deg && m.mn_camera_pitch_deg && m.mn_camera_roll_deg && m.mn_yaw_deg && m.mn_pitch_deg && m.mn_roll_deg);
    EXPECT_NEAR(*m.mn_camera_yaw_deg, num(tags.at("DJI:CameraYaw")), 1e-6);
    EXPECT_NEAR(*m.mn_camera_pitch_deg, num(tags.at("DJI:CameraPitch")), 1e-6);
    EXPECT_NEAR(*m.mn_camera_roll_deg, num(tags.at("DJI:CameraRoll")), 1e-6);
    EXPECT_NEAR(*m.mn_yaw_deg, num(tags.at("DJI:Yaw")), 1e-6);
    EXPECT_NEAR(*m.mn_pitch_deg, num(tags.at("DJI:Pitch")), 1e-6);
    EXPECT_NEAR(*m.mn_roll_deg, num(tags.at("DJI:Roll")), 1e-6);
    EXPECT_NEAR(*m.focal_mm, num(tags.at("ExifIFD:FocalLength")), 1e-9);
    EXPECT_NEAR(*m.focal_35mm, num(tags.at("ExifIFD:FocalLengthIn35mmFormat")), 1e-9);
    EXPECT_EQ(m.datetime, tags.at("ExifIFD:DateTimeOriginal"));
    ASSERT_TRUE(m.time_s);
  }
}

TEST(PhotoMetadata, RealFolderIsATrackInTimeOrderWithGimbalAngles) {
  const auto ref = gapf::testing::readExiftoolReference(kReference);
  const TelemetryTrack t = loadPhotoFolder(kPhotos);
  ASSERT_EQ(t.poses().size(), 4u);
  EXPECT_EQ(t.info.format, "photo metadata");
  EXPECT_EQ(t.info.time_source, "DateTimeOriginal");
  EXPECT_EQ(t.info.altitude_ref, AltitudeRef::RelativeToHome);
  EXPECT_TRUE(t.hasTime());
  const std::vector<std::string> order{"DJI_0010.JPG", "DJI_0012.JPG", "DJI_0019.JPG", "DJI_0022.JPG"};
  for (std::size_t i = 0; i < 4; ++i) {
    const FramePose& p = t.poses()[i];
    SCOPED_TRACE(p.frame);
    EXPECT_EQ(p.frame, order[i]);
    const auto& tags = ref.at(p.frame);
    EXPECT_NEAR(p.geodetic->lat_deg, num(tags.at("Composite:GPSLatitude")), 1e-6);
    EXPECT_NEAR(p.geodetic->lon_deg, num(tags.at("Composite:GPSLongitude")), 1e-6);
    EXPECT_NEAR(p.geodetic->alt_m, num(tags.at("XMP-drone-dji:RelativeAltitude")), 1e-6);
    EXPECT_NEAR(p.heading_deg, num(tags.at("XMP-drone-dji:GimbalYawDegree")), 0.1);
    EXPECT_NEAR(p.pitch_deg, num(tags.at("XMP-drone-dji:GimbalPitchDegree")), 0.1);
    EXPECT_NEAR(p.roll_deg, num(tags.at("XMP-drone-dji:GimbalRollDegree")), 0.1);
    EXPECT_EQ(p.heading_source, AngleSource::PhotoGimbal);
    ASSERT_TRUE(p.camera);
    EXPECT_EQ(p.camera->width, 4000);
    EXPECT_EQ(p.camera->height, 2250);
    // FC220: 26 mm equivalent on the diagonal of its 4000x3000 sensor frame: 26 * 5000 / 43.27 px.
    EXPECT_NEAR(p.camera->fx, 26.0 * 5000.0 / std::hypot(36.0, 24.0), 1e-6);
    EXPECT_NE(p.camera_source.find("FocalLengthIn35mmFilm"), std::string::npos) << p.camera_source;
  }
  // 17:41:41 to 17:52:47.
  EXPECT_DOUBLE_EQ(t.poses().back().t, 11 * 60 + 6.0);
  ASSERT_EQ(t.info.photos.size(), 4u);
  ASSERT_TRUE(t.info.photos[0].takeoff_ground_abs_m);
  EXPECT_NEAR(*t.info.photos[0].takeoff_ground_abs_m, 336.66 - 98.90, 1e-9);
}

TEST(PhotoMetadata, CameraRotationIsDjisYawPitchRoll) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-180, 180), pitch(-90, 30), roll(-180, 180);
  for (int i = 0; i < 200; ++i) {
    const double y = yaw(rng), p = pitch(rng), r = roll(rng);
    EXPECT_LT((cameraRotation(y, p, r) - djiRotation(y, p, r)).norm(), 1e-12) << y << " " << p << " " << r;
  }
}

TEST(PhotoMetadata, NadirYawAndRollTurnAboutTheSameAxis) {
  // Gimbal lock: straight down, yaw 103 and roll 169 is the heading 272 (the independent
  // composition says so too); yaw alone (103) would turn the footprint by 169 degrees.
  EXPECT_LT((djiRotation(103, -90, 169) - djiRotation(272, -90, 0)).norm(), 1e-12);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(4000, 3000, 70);
  const auto a = footprint(cameraRotation(103, -90, 169), k);
  const auto b = footprint(cameraRotation(272, -90, 0), k);
  const auto wrong = footprint(cameraRotation(103, -90, 0), k);
  for (int c = 0; c < 4; ++c) {
    EXPECT_LT((a[c] - b[c]).norm(), 1e-9);
    EXPECT_GT((a[c] - wrong[c]).norm(), 50.0);
  }
  // The image's top edge (corners 0 -> 1 run along x_C) points to heading 272 + 90 = 2 degrees:
  // the camera's up (-y_C) points to the heading.
  const Eigen::Vector2d up = cameraRotation(103, -90, 169).col(1).head<2>() * -1.0;
  EXPECT_NEAR(std::fmod(std::atan2(up.x(), up.y()) * 180 / M_PI + 360.0, 360.0), 272.0, 1e-9);
  // And through the reader: a photo with that pair maps like one with 272, 0.
}

TEST_F(PhotoFiles, NadirPairFromXmpGivesTheSameCameraPose) {
  writeDjiPhoto(dir_ / "a.jpg", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 103, -90, 169));
  writeDjiPhoto(dir_ / "b.jpg", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:01", 272, -90, 0));
  TelemetryTrack t = loadPhotoFolder(dir_);
  t.resolve(geoFrameFor(t));
  const Transform A = cameraPoseOf(t.poses()[0]), B = cameraPoseOf(t.poses()[1]);
  EXPECT_LT((A.linear() - B.linear()).norm(), 1e-6);
}

TEST_F(PhotoFiles, PrecedenceXmpGimbalThenMakerNotesThenFlight) {
  DjiPhotoSpec s = xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 40, -80, 2);
  s.maker_notes = {{0x09, -70.f}, {0x0a, 50.f}, {0x0b, 0.f}, {0x06, 3.f}, {0x07, 60.f}, {0x08, -1.f}};
  writeDjiPhoto(dir_ / "both.jpg", s);
  auto m = readPhotoMetadata(dir_ / "both.jpg");
  ASSERT_TRUE(m.mn_camera_pitch_deg);
  EXPECT_FLOAT_EQ(static_cast<float>(*m.mn_camera_pitch_deg), -70.f);
  auto a = photoAttitude(m);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->source, AngleSource::PhotoGimbal);
  EXPECT_NEAR(a->yaw_deg, 40, 1e-9);

  // MakerNotes only (older models write no XMP); the airframe's angles are not the camera's.
  s.xmp.clear();
  writeDjiPhoto(dir_ / "mn.jpg", s);
  m = readPhotoMetadata(dir_ / "mn.jpg");
  EXPECT_FALSE(m.gimbal_pitch_deg);
  a = photoAttitude(m);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->source, AngleSource::PhotoMakerNotes);
  EXPECT_NEAR(a->yaw_deg, 50, 1e-6);
  EXPECT_NEAR(a->pitch_deg, -70, 1e-6);

  // Flight attitude only: the camera fixed to the airframe.
  s.maker_notes = {{0x06, 3.f}, {0x07, 60.f}, {0x08, -1.f}};
  writeDjiPhoto(dir_ / "flight.jpg", s);
  a = photoAttitude(readPhotoMetadata(dir_ / "flight.jpg"));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->source, AngleSource::PhotoFlight);
  EXPECT_NEAR(a->yaw_deg, 60, 1e-6);
  EXPECT_NEAR(a->pitch_deg, 3, 1e-6);
}

TEST_F(PhotoFiles, MakerNotesOnlyPhotosNeedTheGroundAltitude) {
  DjiPhotoSpec s;
  s.lat = 47.1;
  s.lon = 8.2;
  s.gps_alt = 530.0;
  s.datetime = "2017:05:01 12:00:00";
  s.maker_notes = {{0x09, -90.f}, {0x0a, 15.f}, {0x0b, 0.f}};
  writeDjiPhoto(dir_ / "DJI_0001.JPG", s);
  const std::string e = inputError([&] { loadPhotoFolder(dir_); });
  EXPECT_NE(e.find("DJI_0001.JPG"), std::string::npos) << e;
  EXPECT_NE(e.find("--home LAT,LON,GROUND_ALT"), std::string::npos) << e;
  EXPECT_NE(e.find("--altitude"), std::string::npos) << e;

  PhotoTrackConfig with_ground;
  with_ground.ground_altitude_given = true;
  TelemetryTrack t = loadPhotoFolder(dir_, with_ground);
  EXPECT_EQ(t.poses()[0].geodetic->alt_ref, AltitudeRef::Absolute);
  EXPECT_NEAR(t.poses()[0].geodetic->alt_m, 530.0, 1e-9);
  EXPECT_EQ(t.poses()[0].heading_source, AngleSource::PhotoMakerNotes);
  t.resolve(geoFrameFor(t, HomePoint{47.1, 8.2, 430.0}));
  EXPECT_NEAR(t.poses()[0].p_W->z(), 100.0, 1e-6);

  PhotoTrackConfig fixed_height;
  fixed_height.altitude_m = 80.0;
  t = loadPhotoFolder(dir_, fixed_height);
  EXPECT_EQ(t.poses()[0].geodetic->alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_NEAR(t.poses()[0].geodetic->alt_m, 80.0, 1e-9);
}

TEST_F(PhotoFiles, OrderFromDateTimeOriginalAndSubSeconds) {
  DjiPhotoSpec s = xmpPhoto(53.9, 27.5, "2020:01:01 10:00:05", 0, -90, 0);
  s.subsec = "70";
  writeDjiPhoto(dir_ / "a.jpg", s);
  s.subsec = "25";
  writeDjiPhoto(dir_ / "b.jpg", s);
  s.datetime = "2020:01:01 10:00:04";
  s.subsec = "";
  writeDjiPhoto(dir_ / "c.jpg", s);
  const TelemetryTrack t = loadPhotoFolder(dir_);
  ASSERT_EQ(t.poses().size(), 3u);
  EXPECT_EQ(t.poses()[0].frame, "c.jpg");
  EXPECT_EQ(t.poses()[1].frame, "b.jpg");
  EXPECT_EQ(t.poses()[2].frame, "a.jpg");
  EXPECT_NEAR(t.poses()[1].t, 1.25, 1e-6);  // seconds since 1970 in a double: 2e-7 s resolution
  EXPECT_NEAR(t.poses()[2].t, 1.70, 1e-6);
  EXPECT_EQ(t.poses()[2].index, 2);
}

TEST_F(PhotoFiles, BadInputNamesTheFileAndTheField) {
  // A phone photo: GPS but no attitude.
  DjiPhotoSpec phone;
  phone.make = "Apple";
  phone.model = "iPhone 12";
  phone.lat = 48.1;
  phone.lon = 11.5;
  phone.gps_alt = 520;
  writeDjiPhoto(dir_ / "IMG_0001.jpg", phone);
  PhotoTrackConfig alt;
  alt.altitude_m = 30;
  std::string e = inputError([&] { loadPhotoFolder(dir_, alt); });
  EXPECT_NE(e.find("IMG_0001.jpg"), std::string::npos) << e;
  EXPECT_NE(e.find("no camera attitude"), std::string::npos) << e;
  EXPECT_NE(e.find("GimbalPitchDegree"), std::string::npos) << e;
  fs::remove(dir_ / "IMG_0001.jpg");

  // Not a number, out of range, not a date.
  DjiPhotoSpec s = xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 0, -90, 0);
  s.xmp["GimbalPitchDegree"] = "-9o.0";
  writeDjiPhoto(dir_ / "bad.jpg", s);
  e = inputError([&] { readPhotoMetadata(dir_ / "bad.jpg"); });
  EXPECT_NE(e.find("bad.jpg"), std::string::npos) << e;
  EXPECT_NE(e.find("Xmp.drone-dji.GimbalPitchDegree"), std::string::npos) << e;
  s.xmp["GimbalPitchDegree"] = "-120";
  writeDjiPhoto(dir_ / "bad.jpg", s);
  e = inputError([&] { readPhotoMetadata(dir_ / "bad.jpg"); });
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  s.xmp["GimbalPitchDegree"] = "-90";
  s.datetime = "2020-01-01T10:00";
  writeDjiPhoto(dir_ / "bad.jpg", s);
  e = inputError([&] { readPhotoMetadata(dir_ / "bad.jpg"); });
  EXPECT_NE(e.find("Exif.Photo.DateTimeOriginal"), std::string::npos) << e;
  fs::remove(dir_ / "bad.jpg");

  // Corrupt: a JPEG cut inside its EXIF block; and bytes that are no image at all.
  writeDjiPhoto(dir_ / "cut.jpg", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 0, -90, 0));
  fs::resize_file(dir_ / "cut.jpg", 60);
  e = inputError([&] { readPhotoMetadata(dir_ / "cut.jpg"); });
  EXPECT_NE(e.find("cut.jpg"), std::string::npos) << e;
  { std::ofstream(dir_ / "junk.jpg") << "not a jpeg at all"; }
  e = inputError([&] { readPhotoMetadata(dir_ / "junk.jpg"); });
  EXPECT_NE(e.find("junk.jpg"), std::string::npos) << e;
  EXPECT_NE(e.find("metadata"), std::string::npos) << e;
}

TEST_F(PhotoFiles, PhotosWithoutGpsAreLeftOutAndNoneIsAnError) {
  DjiPhotoSpec nogps = xmpPhoto(0, 0, "2020:01:01 10:00:00", 0, -90, 0);
  nogps.lat.reset();
  nogps.lon.reset();
  writeDjiPhoto(dir_ / "a.jpg", nogps);
  std::string e = inputError([&] { loadPhotoFolder(dir_); });
  EXPECT_NE(e.find("no photo has a GPS position"), std::string::npos) << e;
  EXPECT_NE(e.find(dir_.string()), std::string::npos) << e;
  writeDjiPhoto(dir_ / "b.jpg", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:02", 0, -90, 0));
  const TelemetryTrack t = loadPhotoFolder(dir_);
  ASSERT_EQ(t.poses().size(), 1u);
  EXPECT_EQ(t.poses()[0].frame, "b.jpg");
  ASSERT_EQ(t.info.files_skipped.size(), 1u);
  EXPECT_EQ(t.info.files_skipped[0].first, "a.jpg");
  EXPECT_NE(t.info.files_skipped[0].second.find("GPS"), std::string::npos);
  EXPECT_TRUE(folderHasPhotoGps(dir_));
}

TEST_F(PhotoFiles, TwoFlightsHoursApartAreAnError) {
  writeDjiPhoto(dir_ / "DJI_0001.JPG", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 0, -90, 0));
  writeDjiPhoto(dir_ / "DJI_0002.JPG", xmpPhoto(53.9, 27.5, "2020:01:01 10:00:03", 0, -90, 0));
  writeDjiPhoto(dir_ / "DJI_0500.JPG", xmpPhoto(53.9, 27.5, "2020:01:01 13:12:00", 0, -90, 0));
  const std::string e = inputError([&] { loadPhotoFolder(dir_); });
  EXPECT_NE(e.find("DJI_0002.JPG"), std::string::npos) << e;
  EXPECT_NE(e.find("DJI_0500.JPG"), std::string::npos) << e;
  EXPECT_NE(e.find("3.2 h apart"), std::string::npos) << e;
  EXPECT_NE(e.find("DateTimeOriginal"), std::string::npos) << e;
  PhotoTrackConfig lenient;
  lenient.max_gap_s = 4 * 3600;
  EXPECT_EQ(loadPhotoFolder(dir_, lenient).poses().size(), 3u);
}

TEST_F(PhotoFiles, CameraFromCalibrationFocalPlaneOrTheTable) {
  DjiPhotoSpec s = xmpPhoto(53.9, 27.5, "2020:01:01 10:00:00", 0, -90, 0);
  s.width = 80;
  s.height = 60;
  s.xmp["DewarpData"] = "2020-06-02;70.5,70.1,1.5,-2.0,-0.26,0.11,0.0001,-0.0002,-0.03";
  s.xmp["CalibratedFocalLength"] = "69.0";
  writeDjiPhoto(dir_ / "p.jpg", s);
  auto cam = photoCamera(readPhotoMetadata(dir_ / "p.jpg"));
  ASSERT_TRUE(cam);
  EXPECT_EQ(cam->source, "XMP drone-dji:DewarpData");
  EXPECT_DOUBLE_EQ(cam->k.fx, 70.5);
  EXPECT_DOUBLE_EQ(cam->k.fy, 70.1);
  EXPECT_DOUBLE_EQ(cam->k.cx, 41.5);
  EXPECT_DOUBLE_EQ(cam->k.cy, 28.0);
  EXPECT_DOUBLE_EQ(cam->k.distortion[0], -0.26);
  EXPECT_DOUBLE_EQ(cam->k.distortion[4], -0.03);

  s.xmp.erase("DewarpData");
  s.xmp["CalibratedOpticalCenterX"] = "40.5";
  s.xmp["CalibratedOpticalCenterY"] = "29.5";
  writeDjiPhoto(dir_ / "p.jpg", s);
  cam = photoCamera(readPhotoMetadata(dir_ / "p.jpg"));
  EXPECT_DOUBLE_EQ(cam->k.fx, 69.0);
  EXPECT_DOUBLE_EQ(cam->k.cx, 40.5);
  EXPECT_DOUBLE_EQ(cam->k.cy, 29.5);

  // Focal plane resolution: 4.73 mm x 20 px/mm.
  s.xmp.clear();
  s.focal_plane_x_res = 20.0;
  writeDjiPhoto(dir_ / "p.jpg", s);
  cam = photoCamera(readPhotoMetadata(dir_ / "p.jpg"));
  EXPECT_NEAR(cam->k.fx, 4.73 * 20.0, 1e-9);
  EXPECT_NE(cam->source.find("FocalPlane"), std::string::npos);

  // 35 mm equivalent on a 4:3 image of an unknown model: the image diagonal.
  s.focal_plane_x_res.reset();
  s.model = "XYZ";
  writeDjiPhoto(dir_ / "p.jpg", s);
  cam = photoCamera(readPhotoMetadata(dir_ / "p.jpg"));
  EXPECT_NEAR(cam->k.fx, 26.0 * 100.0 / std::hypot(36.0, 24.0), 1e-9);

  // The table: a Phantom 4 Pro (FC6310) photo with only its model name.
  s.model = "FC6310";
  s.focal_mm.reset();
  s.focal_35mm.reset();
  writeDjiPhoto(dir_ / "p.jpg", s);
  cam = photoCamera(readPhotoMetadata(dir_ / "p.jpg"));
  ASSERT_TRUE(cam);
  EXPECT_NEAR(cam->k.fx, 8.8 / 13.2 * 80, 1e-9);
  EXPECT_NE(cam->source.find("DJI camera table"), std::string::npos);

  s.model = "XYZ";
  writeDjiPhoto(dir_ / "p.jpg", s);
  EXPECT_FALSE(photoCamera(readPhotoMetadata(dir_ / "p.jpg")));
}

TEST(PhotoMetadata, CameraTableAgreesWithDjisThirtyFiveMillimetreFigures) {
  // Each entry's lens and sensor give its published 35 mm equivalent (on the diagonal) within 6 %:
  // a typo in the table fails here.
  for (const auto& e : djiCameraModels()) {
    SCOPED_TRACE(e.model);
    const double sensor_h = e.sensor_width_mm * e.height_px / e.width_px;
    const double f35 = e.focal_mm * std::hypot(36.0, 24.0) / std::hypot(e.sensor_width_mm, sensor_h);
    EXPECT_NEAR(f35 / e.focal_35mm, 1.0, 0.06) << f35;
  }
  for (const char* m : {"FC220", "FC300X", "FC330", "FC350", "FC6310", "FC3170", "FC3582", "L1D-20c"}) EXPECT_TRUE(findDjiCameraModel(m)) << m;
}

TEST(PhotoMetadata, ScaledCameraKeepsTheAspect) {
  CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(4000, 3000, 70);
  k.cx = 2010;
  const CameraIntrinsics h = scaledCamera(k, 2000, 1500, "x.jpg");
  EXPECT_DOUBLE_EQ(h.fx, k.fx / 2);
  EXPECT_DOUBLE_EQ(h.cx, 1005);
  const std::string e = inputError([&] { scaledCamera(k, 2000, 1000, "x.jpg"); });
  EXPECT_NE(e.find("x.jpg"), std::string::npos) << e;
  EXPECT_NE(e.find("--camera"), std::string::npos) << e;
}
