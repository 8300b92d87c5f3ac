#pragma once
// Small JPEGs with DJI-style metadata written by exiv2 (the library gapf reads them with): EXIF GPS
// and lens tags, the XMP drone-dji: namespace, and the DJI MakerNotes of older models (an IFD of
// float entries in Exif.Photo.MakerNote, tags as ExifTool's DJI table). For the tests of
// mapping/photo_metadata and `gapf run` / `gapf telemetry` on photo folders.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gapf::testing {

struct DjiPhotoSpec {
  int width = 64, height = 48;
  std::string make = "DJI", model = "FC220";
  std::optional<double> lat, lon, gps_alt;  // EXIF GPS (degrees, signed; metres above sea level)
  std::string datetime;                     // "YYYY:MM:DD HH:MM:SS"
  std::string subsec;
  std::optional<double> focal_mm, focal_35mm;
  std::optional<double> focal_plane_x_res;  // pixels per mm (FocalPlaneResolutionUnit 4)
  // XMP drone-dji: key (without the prefix) -> text as DJI writes it ("+37.10").
  std::map<std::string, std::string> xmp;
  // DJI MakerNotes float tags (0x06 Pitch, 0x07 Yaw, 0x08 Roll, 0x09 CameraPitch, 0x0a CameraYaw, 0x0b CameraRoll).
  std::map<int, float> maker_notes;
};

// A photo of the default model (FC220, the Mavic Pro: 4.73 mm lens, 26 mm in 35 mm terms) with an
// EXIF GPS fix and its time; the XMP and MakerNotes are the caller's.
inline DjiPhotoSpec mavicProPhoto(double lat, double lon, double gps_alt, const std::string& datetime) {
  DjiPhotoSpec s;
  s.lat = lat;
  s.lon = lon;
  s.gps_alt = gps_alt;
  s.datetime = datetime;
  s.focal_mm = 4.73;
  s.focal_35mm = 26;
  return s;
}

inline std::string rationalDms(double deg) {
  deg = std::abs(deg);
  const int d = static_cast<int>(deg);
  const int m = static_cast<int>((deg - d) * 60.0);
  const long long s = std::llround(((deg - d) * 60.0 - m) * 60.0 * 1e6);
  return std::to_string(d) + "/1 " + std::to_string(m) + "/1 " + std::to_string(s) + "/1000000";
}

// The maker-note IFD, little-endian: entry count, 12-byte entries (FLOAT values inline), next 0.
inline std::vector<Exiv2::byte> djiMakerNoteIfd(const std::map<int, float>& tags) {
  std::vector<Exiv2::byte> b;
  auto u16 = [&](uint16_t v) { b.push_back(static_cast<Exiv2::byte>(v & 0xff)); b.push_back(static_cast<Exiv2::byte>(v >> 8)); };
  auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(static_cast<Exiv2::byte>((v >> (8 * i)) & 0xff)); };
  u16(static_cast<uint16_t>(tags.size() + 1));
  u16(0x01); u16(2); u32(4);  // Make, ASCII "DJI\0" inline
  b.push_back('D'); b.push_back('J'); b.push_back('I'); b.push_back(0);
  for (const auto& [tag, v] : tags) {
    u16(static_cast<uint16_t>(tag));
    u16(11);  // FLOAT
    u32(1);
    uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  u32(0);
  return b;
}

inline void writeDjiPhoto(const std::filesystem::path& file, const DjiPhotoSpec& s) {
  cv::Mat img(s.height, s.width, CV_8UC3, cv::Scalar(90, 120, 100));
  if (!cv::imwrite(file.string(), img)) throw std::runtime_error("cannot write " + file.string());
  Exiv2::XmpParser::initialize();
  Exiv2::XmpProperties::registerNs("http://www.dji.com/drone-dji/1.0/", "drone-dji");
  auto image = Exiv2::ImageFactory::open(file.string());
  image->readMetadata();
  Exiv2::ExifData exif;
  if (!s.make.empty()) exif["Exif.Image.Make"] = s.make;
  if (!s.model.empty()) exif["Exif.Image.Model"] = s.model;
  if (s.lat) {
    exif["Exif.GPSInfo.GPSLatitudeRef"] = *s.lat < 0 ? "S" : "N";
    exif["Exif.GPSInfo.GPSLatitude"] = rationalDms(*s.lat);
  }
  if (s.lon) {
    exif["Exif.GPSInfo.GPSLongitudeRef"] = *s.lon < 0 ? "W" : "E";
    exif["Exif.GPSInfo.GPSLongitude"] = rationalDms(*s.lon);
  }
  if (s.gps_alt) {
    exif["Exif.GPSInfo.GPSAltitudeRef"] = *s.gps_alt < 0 ? "1" : "0";
    exif["Exif.GPSInfo.GPSAltitude"] = std::to_string(std::llround(std::abs(*s.gps_alt) * 1000)) + "/1000";
  }
  if (!s.datetime.empty()) exif["Exif.Photo.DateTimeOriginal"] = s.datetime;
  if (!s.subsec.empty()) exif["Exif.Photo.SubSecTimeOriginal"] = s.subsec;
  if (s.focal_mm) exif["Exif.Photo.FocalLength"] = std::to_string(std::llround(*s.focal_mm * 100)) + "/100";
  if (s.focal_35mm) exif["Exif.Photo.FocalLengthIn35mmFilm"] = std::to_string(std::llround(*s.focal_35mm));
  if (s.focal_plane_x_res) {
    exif["Exif.Photo.FocalPlaneXResolution"] = std::to_string(std::llround(*s.focal_plane_x_res * 1000)) + "/1000";
    exif["Exif.Photo.FocalPlaneYResolution"] = std::to_string(std::llround(*s.focal_plane_x_res * 1000)) + "/1000";
    exif["Exif.Photo.FocalPlaneResolutionUnit"] = "4";
  }
  if (!s.maker_notes.empty()) {
    const auto ifd = djiMakerNoteIfd(s.maker_notes);
    Exiv2::DataValue v(Exiv2::undefined);
    v.read(ifd.data(), static_cast<long>(ifd.size()));
    exif.add(Exiv2::ExifKey("Exif.Photo.MakerNote"), &v);
  }
  image->setExifData(exif);
  Exiv2::XmpData xmp;
  for (const auto& [k, v] : s.xmp) xmp["Xmp.drone-dji." + k] = v;
  image->setXmpData(xmp);
  image->writeMetadata();
}

}  // namespace gapf::testing
