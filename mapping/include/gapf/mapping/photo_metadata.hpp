#pragma once
// Pose and camera from the photos' own metadata (DJI stills), read with exiv2: EXIF GPS, the DJI
// XMP namespace drone-dji: and, for older models without it, the DJI MakerNotes. A folder of such
// photos becomes a TelemetryTrack like a pose file or SRT (mapping/README.md "DJI photos": the
// fields read, the precedence of the angle sources, the altitude references, the camera table).
#include "gapf/common/camera.hpp"
#include "gapf/mapping/telemetry.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gapf::mapping {

// What one photo's metadata says; a field the file lacks stays empty. Angles in degrees as DJI
// writes them (yaw clockwise from north, pitch -90 = nadir, roll about the optical axis: the
// convention of gapf/common/camera.hpp), altitudes in metres.
struct PhotoMetadata {
  std::string file;            // as given
  std::string make, model;     // Exif.Image.Make / Model
  int width = 0, height = 0;   // the image data's pixel size (its JPEG frame header), from exiv2
  // EXIF GPS: degrees (south / west negative); altitude above sea level (GPSAltitudeRef 1: below).
  std::optional<double> lat_deg, lon_deg, gps_alt_m;
  // XMP drone-dji: RelativeAltitude (above the take-off point), AbsoluteAltitude (above sea level).
  std::optional<double> relative_alt_m, absolute_alt_m;
  std::optional<double> gimbal_yaw_deg, gimbal_pitch_deg, gimbal_roll_deg;  // drone-dji:Gimbal*Degree
  std::optional<double> flight_yaw_deg, flight_pitch_deg, flight_roll_deg;  // drone-dji:Flight*Degree
  // DJI MakerNotes (Exif.DJI.*): the camera's attitude and the airframe's.
  std::optional<double> mn_camera_yaw_deg, mn_camera_pitch_deg, mn_camera_roll_deg;
  std::optional<double> mn_yaw_deg, mn_pitch_deg, mn_roll_deg;
  // Calibration: drone-dji:CalibratedFocalLength and CalibratedOpticalCenterX/Y [px];
  // drone-dji:DewarpData "date;fx,fy,cx,cy,k1,k2,p1,p2,k3" (cx, cy: offsets from the image centre).
  std::optional<double> calibrated_focal_px, calibrated_cx_px, calibrated_cy_px;
  std::optional<std::string> dewarp_data;
  // drone-dji:ImageSource of multi-camera payloads (H20T, Mavic 3T): "WideCamera", "ZoomCamera",
  // "InfraredCamera", ...; empty when absent. Thermal images are left out of a photo track.
  std::string image_source;
  // EXIF lens: FocalLength [mm], FocalLengthIn35mmFilm [mm], FocalPlaneX/YResolution [px per unit].
  std::optional<double> focal_mm, focal_35mm, focal_plane_x_res, focal_plane_y_res;
  std::optional<double> focal_plane_unit_mm;  // FocalPlaneResolutionUnit in mm (inch 25.4, cm 10, mm 1, um 0.001)
  // DateTimeOriginal (+ SubSecTimeOriginal) as seconds since 1970-01-01 of the camera's clock
  // (EXIF gives no time zone: only differences are used).
  std::optional<double> time_s;
  std::string datetime;  // as written, with the sub-seconds
};

// Reads one photo's metadata. Throws gapf::InputError naming the file for a file exiv2 cannot open
// or whose metadata is corrupt, and the file and the field ("Exif.GPSInfo.GPSLatitude",
// "Xmp.drone-dji.GimbalPitchDegree", ...) for a value that is not a finite number or out of range.
PhotoMetadata readPhotoMetadata(const std::filesystem::path& file);

// The camera's attitude by precedence: XMP gimbal, else MakerNotes camera, else the flight
// attitude with the gimbal assumed level (the camera fixed to the airframe at its zero); each
// angle with its source. std::nullopt: no attitude at all (a phone photo).
struct PhotoAttitude {
  double yaw_deg = 0.0, pitch_deg = -90.0, roll_deg = 0.0;
  AngleSource source = AngleSource::Default;
  std::string fields;  // what was read, for path.json ("drone-dji:GimbalYawDegree/PitchDegree/RollDegree")
};
std::optional<PhotoAttitude> photoAttitude(const PhotoMetadata& m);

// One entry of the built-in table of DJI cameras (mapping/README.md "DJI photos" cites its
// sources): the EXIF model name, the nominal sensor width, the lens's focal length and the full
// still size of the sensor's native aspect.
struct DjiCameraModel {
  const char* model;
  const char* drone;
  double sensor_width_mm;
  double focal_mm;
  int width_px, height_px;
  double focal_35mm;  // DJI's published 35 mm equivalent (a cross-check of the other figures)
};
const std::vector<DjiCameraModel>& djiCameraModels();
const DjiCameraModel* findDjiCameraModel(const std::string& model);

// The camera from the metadata, in the photo's own pixel size, by precedence: XMP calibrated
// values (DewarpData, else CalibratedFocalLength / OpticalCenter), else EXIF FocalLength with the
// focal-plane resolution, else FocalLengthIn35mmFilm (on the diagonal of the sensor's native
// frame when the table knows the model, else of the image), else the DJI table. `source` says
// which. std::nullopt: nothing to derive it from.
struct PhotoCamera {
  CameraIntrinsics k;
  std::string source;
};
std::optional<PhotoCamera> photoCamera(const PhotoMetadata& m);

// `k` for an image of width x height of the same aspect (a resized copy): focal lengths and
// principal point scaled. Throws gapf::InputError when the aspect differs by more than 1 %.
CameraIntrinsics scaledCamera(const CameraIntrinsics& k, int width, int height, const std::string& what);

struct PhotoTrackConfig {
  // --altitude: the height above the ground of every photo (replaces the metadata's altitudes).
  std::optional<double> altitude_m;
  // --home LAT,LON,GROUND_ALT given: photos with only sea-level altitudes can be placed.
  bool ground_altitude_given = false;
  // Two photos taken further apart than this (DateTimeOriginal) are two flights: an error.
  double max_gap_s = 3600.0;
  // Take-off ground heights (AbsoluteAltitude - RelativeAltitude) spreading more than this: a warning.
  double takeoff_spread_warn_m = 3.0;
};

// The photos' track: one pose per photo with a GPS position (frame = the file name, index = its
// place in time order: DateTimeOriginal + SubSecTimeOriginal, then the file name), its attitude
// and camera (FramePose::camera). A photo without GPS is left out with a warning (listed in
// info.files_skipped); none with GPS, a photo without any attitude, sea-level altitudes without
// --home's ground altitude or --altitude, two flights hours apart: gapf::InputError naming the
// file and the field.
TelemetryTrack loadPhotoTrack(const std::vector<std::filesystem::path>& photos, const std::string& source,
                              const PhotoTrackConfig& cfg = {});
// The JPEG and TIFF files of `dir` (not its subfolders), by name.
std::vector<std::filesystem::path> photoFiles(const std::filesystem::path& dir);
TelemetryTrack loadPhotoFolder(const std::filesystem::path& dir, const PhotoTrackConfig& cfg = {});
// True when some photo of `dir` carries an EXIF GPS position (so that the folder is its own
// telemetry), or metadata with a broken field (loading the folder then names it). Files exiv2
// cannot read count as without.
// `max_photos`: look at no more than the first this many (by name), for a quick "is this a
// camera's folder" test.
bool folderHasPhotoGps(const std::filesystem::path& dir, std::size_t max_photos = static_cast<std::size_t>(-1));

}  // namespace gapf::mapping
