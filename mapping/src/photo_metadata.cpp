// Pose and camera from the photos' own metadata, read with exiv2 (photo_metadata.hpp; the fields,
// the precedence and the camera table's sources: mapping/README.md "DJI photos").
#include "gapf/mapping/photo_metadata.hpp"

#include "gapf/common/input_error.hpp"
#include "gapf/common/log.hpp"
#include "gapf/common/number_text.hpp"
#include "text_util.hpp"

// exiv2 0.27's Image::AutoPtr is a std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <set>

namespace gapf::mapping {

namespace {

namespace fs = std::filesystem;

constexpr double kFullFrameDiagonalMm = 43.266615305567875;  // hypot(36, 24): the 35 mm frame

void initExiv2() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::XmpParser::initialize();
    // exiv2's own warnings (odd maker-note offsets and the like) go to the debug log.
    Exiv2::LogMsg::setHandler([](int level, const char* s) {
      std::string msg(s ? s : "");
      while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
      if (level >= Exiv2::LogMsg::error) log::debug("exiv2 error: {}", msg);
      else log::debug("exiv2: {}", msg);
    });
  });
}

[[noreturn]] void fieldError(const std::string& file, const std::string& field, const std::string& problem) {
  throw InputError(problem, {file, 0, field});
}

double checkedNumber(std::optional<double> v, const std::string& text, const std::string& file, const std::string& field) {
  if (!v) fieldError(file, field, "\"" + text + "\" is not a finite number");
  return *v;
}

double rationalValue(const Exiv2::Exifdatum& d, long i, const std::string& file) {
  const Exiv2::Rational r = d.toRational(i);
  if (r.second == 0) fieldError(file, d.key(), "component " + std::to_string(i + 1) + " is a fraction with denominator 0");
  const double v = static_cast<double>(r.first) / static_cast<double>(r.second);
  if (!std::isfinite(v) || v < 0.0) fieldError(file, d.key(), "component " + std::to_string(i + 1) + " is not a non-negative number");
  return v;
}

// Degrees from the EXIF degrees, minutes, seconds rationals.
double dmsValue(const Exiv2::Exifdatum& d, const std::string& file) {
  if (d.count() != 3) fieldError(file, d.key(), "has " + std::to_string(d.count()) + " values, expected degrees, minutes, seconds");
  return rationalValue(d, 0, file) + rationalValue(d, 1, file) / 60.0 + rationalValue(d, 2, file) / 3600.0;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

// "YYYY:MM:DD HH:MM:SS" (EXIF 2.3, 4.6.5) plus the SubSecTime digits as a fraction.
std::optional<double> exifTime(const std::string& dt, const std::string& subsec, const std::string& file) {
  if (dt.empty() || dt.find_first_not_of(" :") == std::string::npos) return std::nullopt;  // "    :  :     :  :  ": unknown
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char tail = 0;
  if (std::sscanf(dt.c_str(), "%4d:%2d:%2d %2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &tail) != 6 || mo < 1 || mo > 12 || d < 1 ||
      d > 31 || h > 24 || mi > 59 || s > 60 || y < 1900)
    fieldError(file, "Exif.Photo.DateTimeOriginal", "\"" + dt + "\" is not a date \"YYYY:MM:DD HH:MM:SS\"");
  double t = static_cast<double>(detail::daysFromCivil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d))) * 86400.0 + h * 3600.0 + mi * 60.0 + s;
  if (!subsec.empty()) {
    if (subsec.find_first_not_of("0123456789") != std::string::npos || subsec.size() > 9)
      fieldError(file, "Exif.Photo.SubSecTimeOriginal", "\"" + subsec + "\" is not a run of decimal digits");
    t += std::stod("0." + subsec);
  }
  return t;
}

// The DJI MakerNotes of exiv2 0.27, which keeps them as raw bytes (Exif.Photo.MakerNote): an IFD in
// the file's byte order whose float entries hold the angles (tags as ExifTool's DJI table:
// 0x06 Pitch, 0x07 Yaw, 0x08 Roll, 0x09 CameraPitch, 0x0a CameraYaw, 0x0b CameraRoll). exiv2's
// own TIFF decoder reads it once it is given a TIFF header; only the inline (4-byte float) values
// are used, so the entries' offsets, which point into the main EXIF block, do not matter.
std::map<int, double> djiMakerNoteFloats(const Exiv2::Exifdatum& note, Exiv2::ByteOrder order, const std::string& file) {
  std::map<int, double> out;
  const long size = note.size();
  if (size < 2 || size > (1 << 20)) return out;
  std::vector<Exiv2::byte> tiff(8 + static_cast<std::size_t>(size));
  const bool little = order != Exiv2::bigEndian;
  const Exiv2::byte header_ii[8] = {'I', 'I', 42, 0, 8, 0, 0, 0};
  const Exiv2::byte header_mm[8] = {'M', 'M', 0, 42, 0, 0, 0, 8};
  std::copy(little ? header_ii : header_mm, (little ? header_ii : header_mm) + 8, tiff.begin());
  note.copy(tiff.data() + 8, order);
  Exiv2::ExifData decoded;
  try {
    Exiv2::ExifParser::decode(decoded, tiff.data(), static_cast<uint32_t>(tiff.size()));
  } catch (const std::exception& e) {
    fieldError(file, "Exif.Photo.MakerNote", std::string("DJI maker notes that exiv2 cannot decode: ") + e.what());
  }
  for (const auto& d : decoded) {
    if (d.typeId() != Exiv2::tiffFloat || d.count() != 1 || d.groupName() != "Image") continue;
    const double v = d.toFloat(0);
    if (!std::isfinite(v)) fieldError(file, "Exif.Photo.MakerNote", "DJI maker-note tag " + std::to_string(d.tag()) + " is not a finite number");
    out[d.tag()] = v;
  }
  return out;
}

void checkAngle(const std::optional<double>& v, double lo, double hi, const std::string& file, const std::string& field) {
  if (v && (*v < lo || *v > hi))
    fieldError(file, field, std::to_string(*v) + " degrees is out of range [" + std::to_string(static_cast<int>(lo)) + ", " +
                                std::to_string(static_cast<int>(hi)) + "]");
}

std::string lowerCopy(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string fmt1(double v) { return significantDigits(v, 4); }

}  // namespace

PhotoMetadata readPhotoMetadata(const fs::path& path) {
  initExiv2();
  PhotoMetadata m;
  m.file = path.string();
  const std::string& file = m.file;
  if (!fs::is_regular_file(path)) throw InputError("no such photo", {file, 0, ""});
  Exiv2::Image::AutoPtr image;
  try {
    image = Exiv2::ImageFactory::open(path.string());
    if (!image.get()) throw InputError("not an image exiv2 can read", {file, 0, ""});
    image->readMetadata();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("corrupt or unreadable metadata (exiv2: ") + e.what() + ")", {file, 0, ""});
  }
  m.width = image->pixelWidth();
  m.height = image->pixelHeight();
  const Exiv2::ExifData& exif = image->exifData();
  const Exiv2::XmpData& xmp = image->xmpData();

  std::string lat_ref, lon_ref, subsec, datetime_digitized;
  const Exiv2::Exifdatum* lat = nullptr;
  const Exiv2::Exifdatum* lon = nullptr;
  const Exiv2::Exifdatum* alt = nullptr;
  const Exiv2::Exifdatum* maker_note = nullptr;
  int alt_ref = 0;
  std::optional<double> fp_unit_code;
  try {
    for (const auto& d : exif) {
      const std::string key = d.key();
      if (key == "Exif.Image.Make") m.make = trimmed(d.toString());
      else if (key == "Exif.Image.Model") m.model = trimmed(d.toString());
      else if (key == "Exif.GPSInfo.GPSLatitude") lat = &d;
      else if (key == "Exif.GPSInfo.GPSLongitude") lon = &d;
      else if (key == "Exif.GPSInfo.GPSAltitude") alt = &d;
      else if (key == "Exif.GPSInfo.GPSLatitudeRef") lat_ref = trimmed(d.toString());
      else if (key == "Exif.GPSInfo.GPSLongitudeRef") lon_ref = trimmed(d.toString());
      else if (key == "Exif.GPSInfo.GPSAltitudeRef") alt_ref = static_cast<int>(d.toLong(0));
      else if (key == "Exif.Photo.DateTimeOriginal") m.datetime = trimmed(d.toString());
      else if (key == "Exif.Photo.SubSecTimeOriginal") subsec = trimmed(d.toString());
      else if (key == "Exif.Photo.FocalLength" && d.count() >= 1) m.focal_mm = rationalValue(d, 0, file);
      else if (key == "Exif.Photo.FocalLengthIn35mmFilm" && d.count() >= 1) m.focal_35mm = static_cast<double>(d.toLong(0));
      else if (key == "Exif.Photo.FocalPlaneXResolution" && d.count() >= 1) m.focal_plane_x_res = rationalValue(d, 0, file);
      else if (key == "Exif.Photo.FocalPlaneYResolution" && d.count() >= 1) m.focal_plane_y_res = rationalValue(d, 0, file);
      else if (key == "Exif.Photo.FocalPlaneResolutionUnit") fp_unit_code = static_cast<double>(d.toLong(0));
      else if (key == "Exif.Photo.MakerNote") maker_note = &d;
      else if (d.groupName() == "DJI") {  // exiv2 0.28 and later decode the DJI maker notes themselves
        const std::string tag = d.tagName();
        const double v = d.toFloat(0);
        if (!std::isfinite(v)) fieldError(file, key, "is not a finite number");
        if (tag == "CameraPitch") m.mn_camera_pitch_deg = v;
        else if (tag == "CameraYaw") m.mn_camera_yaw_deg = v;
        else if (tag == "CameraRoll") m.mn_camera_roll_deg = v;
        else if (tag == "Pitch") m.mn_pitch_deg = v;
        else if (tag == "Yaw") m.mn_yaw_deg = v;
        else if (tag == "Roll") m.mn_roll_deg = v;
      }
    }
    if (lat || lon) {
      if (!lat || !lon) fieldError(file, lat ? "Exif.GPSInfo.GPSLongitude" : "Exif.GPSInfo.GPSLatitude", "missing (the other coordinate is there)");
      double la = dmsValue(*lat, file), lo = dmsValue(*lon, file);
      if (lat_ref == "S") la = -la;
      else if (!lat_ref.empty() && lat_ref != "N") fieldError(file, "Exif.GPSInfo.GPSLatitudeRef", "\"" + lat_ref + "\" is neither N nor S");
      if (lon_ref == "W") lo = -lo;
      else if (!lon_ref.empty() && lon_ref != "E") fieldError(file, "Exif.GPSInfo.GPSLongitudeRef", "\"" + lon_ref + "\" is neither E nor W");
      if (std::abs(la) > 90.0) fieldError(file, "Exif.GPSInfo.GPSLatitude", "latitude " + std::to_string(la) + " is out of range [-90, 90]");
      if (std::abs(lo) > 180.0) fieldError(file, "Exif.GPSInfo.GPSLongitude", "longitude " + std::to_string(lo) + " is out of range [-180, 180]");
      m.lat_deg = la;
      m.lon_deg = lo;
    }
    if (alt && alt->count() >= 1) m.gps_alt_m = (alt_ref == 1 ? -1.0 : 1.0) * rationalValue(*alt, 0, file);
    if (maker_note && lowerCopy(m.make).find("dji") != std::string::npos && !m.mn_camera_pitch_deg && !m.mn_yaw_deg) {
      const auto f = djiMakerNoteFloats(*maker_note, image->byteOrder(), file);
      auto get = [&](int tag) -> std::optional<double> {
        const auto it = f.find(tag);
        return it == f.end() ? std::nullopt : std::optional<double>(it->second);
      };
      m.mn_pitch_deg = get(0x06);
      m.mn_yaw_deg = get(0x07);
      m.mn_roll_deg = get(0x08);
      m.mn_camera_pitch_deg = get(0x09);
      m.mn_camera_yaw_deg = get(0x0a);
      m.mn_camera_roll_deg = get(0x0b);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("corrupt EXIF metadata (exiv2: ") + e.what() + ")", {file, 0, ""});
  }
  if (fp_unit_code) {
    const int u = static_cast<int>(*fp_unit_code);
    if (u == 2) m.focal_plane_unit_mm = 25.4;
    else if (u == 3) m.focal_plane_unit_mm = 10.0;
    else if (u == 4) m.focal_plane_unit_mm = 1.0;
    else if (u == 5) m.focal_plane_unit_mm = 0.001;
  }
  if (m.focal_35mm && *m.focal_35mm <= 0.0) m.focal_35mm.reset();  // 0: unknown (EXIF 2.3)
  if (m.focal_mm && *m.focal_mm <= 0.0) m.focal_mm.reset();

  // XMP drone-dji: values are text ("+37.10").
  for (const auto& d : xmp) {
    if (d.groupName() != "drone-dji") continue;
    const std::string tag = d.tagName();
    const std::string text = trimmed(d.toString());
    const std::string key = d.key();
    auto number = [&] { return checkedNumber(detail::parseDouble(text), text, file, key); };
    if (tag == "RelativeAltitude") m.relative_alt_m = number();
    else if (tag == "AbsoluteAltitude") m.absolute_alt_m = number();
    else if (tag == "GimbalYawDegree") m.gimbal_yaw_deg = number();
    else if (tag == "GimbalPitchDegree") m.gimbal_pitch_deg = number();
    else if (tag == "GimbalRollDegree") m.gimbal_roll_deg = number();
    else if (tag == "FlightYawDegree") m.flight_yaw_deg = number();
    else if (tag == "FlightPitchDegree") m.flight_pitch_deg = number();
    else if (tag == "FlightRollDegree") m.flight_roll_deg = number();
    else if (tag == "CalibratedFocalLength") m.calibrated_focal_px = number();
    else if (tag == "CalibratedOpticalCenterX") m.calibrated_cx_px = number();
    else if (tag == "CalibratedOpticalCenterY") m.calibrated_cy_px = number();
    else if (tag == "DewarpData") m.dewarp_data = text;
    else if (tag == "ImageSource") m.image_source = text;
  }
  if (m.calibrated_focal_px && !(*m.calibrated_focal_px > 0.0))
    fieldError(file, "Xmp.drone-dji.CalibratedFocalLength", "must be a positive number of pixels");
  for (const auto& [v, field, lo, hi] :
       {std::tuple{&m.gimbal_pitch_deg, "Xmp.drone-dji.GimbalPitchDegree", -90.0, 90.0},
        std::tuple{&m.flight_pitch_deg, "Xmp.drone-dji.FlightPitchDegree", -90.0, 90.0},
        std::tuple{&m.mn_camera_pitch_deg, "Exif.DJI.CameraPitch", -90.0, 90.0},
        std::tuple{&m.mn_pitch_deg, "Exif.DJI.Pitch", -90.0, 90.0},
        std::tuple{&m.gimbal_yaw_deg, "Xmp.drone-dji.GimbalYawDegree", -360.0, 360.0},
        std::tuple{&m.gimbal_roll_deg, "Xmp.drone-dji.GimbalRollDegree", -360.0, 360.0},
        std::tuple{&m.flight_yaw_deg, "Xmp.drone-dji.FlightYawDegree", -360.0, 360.0},
        std::tuple{&m.flight_roll_deg, "Xmp.drone-dji.FlightRollDegree", -360.0, 360.0},
        std::tuple{&m.mn_camera_yaw_deg, "Exif.DJI.CameraYaw", -360.0, 360.0},
        std::tuple{&m.mn_camera_roll_deg, "Exif.DJI.CameraRoll", -360.0, 360.0},
        std::tuple{&m.mn_yaw_deg, "Exif.DJI.Yaw", -360.0, 360.0},
        std::tuple{&m.mn_roll_deg, "Exif.DJI.Roll", -360.0, 360.0}})
    checkAngle(*v, lo, hi, file, field);
  m.time_s = exifTime(m.datetime, subsec, file);
  if (!subsec.empty()) m.datetime += "." + subsec;
  return m;
}

std::optional<PhotoAttitude> photoAttitude(const PhotoMetadata& m) {
  PhotoAttitude a;
  if (m.gimbal_pitch_deg && m.gimbal_yaw_deg) {
    a = {*m.gimbal_yaw_deg, *m.gimbal_pitch_deg, m.gimbal_roll_deg.value_or(0.0), AngleSource::PhotoGimbal,
         m.gimbal_roll_deg ? "drone-dji:GimbalYawDegree/PitchDegree/RollDegree" : "drone-dji:GimbalYawDegree/PitchDegree (no roll: 0)"};
    return a;
  }
  if (m.mn_camera_pitch_deg && m.mn_camera_yaw_deg) {
    a = {*m.mn_camera_yaw_deg, *m.mn_camera_pitch_deg, m.mn_camera_roll_deg.value_or(0.0), AngleSource::PhotoMakerNotes,
         m.mn_camera_roll_deg ? "MakerNotes CameraYaw/CameraPitch/CameraRoll" : "MakerNotes CameraYaw/CameraPitch (no roll: 0)"};
    return a;
  }
  if (m.flight_yaw_deg) {
    a = {*m.flight_yaw_deg, m.flight_pitch_deg.value_or(0.0), m.flight_roll_deg.value_or(0.0), AngleSource::PhotoFlight,
         "drone-dji:FlightYawDegree/PitchDegree/RollDegree, gimbal assumed level"};
    return a;
  }
  if (m.mn_yaw_deg) {
    a = {*m.mn_yaw_deg, m.mn_pitch_deg.value_or(0.0), m.mn_roll_deg.value_or(0.0), AngleSource::PhotoFlight,
         "MakerNotes Yaw/Pitch/Roll (airframe), gimbal assumed level"};
    return a;
  }
  return std::nullopt;
}

// Sources: DJI's published specifications of each drone (sensor format, lens focal length or its
// 35 mm equivalent, the largest 4:3 or 3:2 still) and the model names DJI writes into EXIF, as
// listed by ExifTool and OpenDroneMap; sensor widths are the nominal widths of the formats (1/2.3"
// 6.17 mm, 1/2" 6.4 mm, 1/1.3" 9.7 mm, 1" 13.2 mm). mapping/README.md "DJI photos" has the table.
const std::vector<DjiCameraModel>& djiCameraModels() {
  static const std::vector<DjiCameraModel> table = {
      {"FC220", "Mavic Pro", 6.17, 4.73, 4000, 3000, 26.0},
      {"FC300S", "Phantom 3 Advanced", 6.17, 3.61, 4000, 3000, 20.0},
      {"FC300X", "Phantom 3 Professional", 6.17, 3.61, 4000, 3000, 20.0},
      {"FC330", "Phantom 4", 6.17, 3.61, 4000, 3000, 20.0},
      {"FC350", "Inspire 1 (Zenmuse X3)", 6.17, 3.61, 4000, 3000, 20.0},
      {"FC2103", "Mavic Air", 6.17, 4.49, 4056, 3040, 24.0},
      {"FC3170", "Mavic Air 2", 6.4, 4.49, 8000, 6000, 24.0},
      {"FC3582", "Mini 3 Pro", 9.7, 6.72, 8064, 6048, 24.0},
      {"FC6310", "Phantom 4 Pro / Advanced", 13.2, 8.8, 5472, 3648, 24.0},
      {"FC6310R", "Phantom 4 RTK", 13.2, 8.8, 5472, 3648, 24.0},
      {"FC6310S", "Phantom 4 Pro V2.0", 13.2, 8.8, 5472, 3648, 24.0},
      {"FC7303", "Mini 2", 6.17, 4.49, 4000, 3000, 24.0},
      {"L1D-20c", "Mavic 2 Pro (Hasselblad)", 13.2, 10.26, 5472, 3648, 28.0},
  };
  return table;
}

const DjiCameraModel* findDjiCameraModel(const std::string& model) {
  const std::string want = lowerCopy(trimmed(model));
  for (const auto& e : djiCameraModels())
    if (lowerCopy(e.model) == want) return &e;
  return nullptr;
}

std::optional<PhotoCamera> photoCamera(const PhotoMetadata& m) {
  const int W = m.width, H = m.height;
  if (W <= 0 || H <= 0) return std::nullopt;
  CameraIntrinsics k;
  k.width = W;
  k.height = H;
  k.cx = 0.5 * W;
  k.cy = 0.5 * H;
  const DjiCameraModel* table = findDjiCameraModel(m.model);
  if (m.dewarp_data) {
    // "YYYY-MM-DD;fx,fy,cx,cy,k1,k2,p1,p2,k3" (the date is missing on some firmware); cx, cy are
    // offsets of the principal point from the image centre.
    std::string list = *m.dewarp_data;
    if (const auto semi = list.find(';'); semi != std::string::npos) list = list.substr(semi + 1);
    std::vector<double> v;
    std::size_t start = 0;
    while (start <= list.size()) {
      const std::size_t comma = std::min(list.find(',', start), list.size());
      const std::string part = list.substr(start, comma - start);
      const auto x = detail::parseDouble(part);
      if (!x) fieldError(m.file, "Xmp.drone-dji.DewarpData", "\"" + part + "\" is not a number (expected \"date;fx,fy,cx,cy,k1,k2,p1,p2,k3\")");
      v.push_back(*x);
      start = comma + 1;
    }
    if (v.size() != 9 || !(v[0] > 0.0) || !(v[1] > 0.0))
      fieldError(m.file, "Xmp.drone-dji.DewarpData", "expected \"date;fx,fy,cx,cy,k1,k2,p1,p2,k3\" with positive fx, fy, got " +
                                                         std::to_string(v.size()) + " numbers");
    k.fx = v[0];
    k.fy = v[1];
    k.cx = 0.5 * W + v[2];
    k.cy = 0.5 * H + v[3];
    k.distortion = {v[4], v[5], v[6], v[7], v[8]};
    return PhotoCamera{k, "XMP drone-dji:DewarpData"};
  }
  if (m.calibrated_focal_px) {
    k.fx = k.fy = *m.calibrated_focal_px;
    if (m.calibrated_cx_px) k.cx = *m.calibrated_cx_px;
    if (m.calibrated_cy_px) k.cy = *m.calibrated_cy_px;
    return PhotoCamera{k, "XMP drone-dji:CalibratedFocalLength" + std::string(m.calibrated_cx_px ? "/CalibratedOpticalCenterX/Y" : "")};
  }
  if (m.focal_mm && m.focal_plane_x_res && m.focal_plane_unit_mm && *m.focal_plane_x_res > 0.0) {
    k.fx = *m.focal_mm * *m.focal_plane_x_res / *m.focal_plane_unit_mm;
    k.fy = m.focal_plane_y_res && *m.focal_plane_y_res > 0.0 ? *m.focal_mm * *m.focal_plane_y_res / *m.focal_plane_unit_mm : k.fx;
    return PhotoCamera{k, "EXIF FocalLength " + fmt1(*m.focal_mm) + " mm with FocalPlaneX/YResolution"};
  }
  if (m.focal_35mm) {
    // The 35 mm equivalent is the focal length on the diagonal (CIPA DC-008): of the sensor's own
    // frame when the table knows it (a 16:9 still is a crop of the 4:3 sensor at the full width).
    double diag_px = std::hypot(W, H);
    std::string on = "the image diagonal";
    if (table && std::abs(static_cast<double>(W) / H - static_cast<double>(table->width_px) / table->height_px) > 0.01) {
      diag_px = W * std::hypot(table->width_px, table->height_px) / table->width_px;
      on = "the diagonal of the " + std::string(table->model) + "'s " + std::to_string(table->width_px) + "x" +
           std::to_string(table->height_px) + " frame at the image's width";
    }
    k.fx = k.fy = *m.focal_35mm * diag_px / kFullFrameDiagonalMm;
    return PhotoCamera{k, "EXIF FocalLengthIn35mmFilm " + fmt1(*m.focal_35mm) + " mm on " + on};
  }
  if (table) {
    const double f = m.focal_mm.value_or(table->focal_mm);
    k.fx = k.fy = f / table->sensor_width_mm * W;  // a crop keeps the full width
    return PhotoCamera{k, "DJI camera table (" + std::string(table->model) + ": " + fmt1(table->sensor_width_mm) + " mm wide sensor, " +
                              fmt1(f) + " mm lens" + (m.focal_mm ? " from EXIF FocalLength" : "") + ")"};
  }
  return std::nullopt;
}

CameraIntrinsics scaledCamera(const CameraIntrinsics& k, int width, int height, const std::string& what) {
  if (k.width == width && k.height == height) return k;
  const double sx = static_cast<double>(width) / k.width, sy = static_cast<double>(height) / k.height;
  if (std::abs(sx / sy - 1.0) > 0.01)
    throw InputError("the image is " + std::to_string(width) + "x" + std::to_string(height) + " but its metadata's camera is for " +
                         std::to_string(k.width) + "x" + std::to_string(k.height) + " (another aspect): give --camera FILE",
                     {what, 0, ""});
  CameraIntrinsics s = k;
  s.width = width;
  s.height = height;
  s.fx *= sx;
  s.fy *= sy;
  s.cx *= sx;
  s.cy *= sy;
  return s;
}

std::vector<fs::path> photoFiles(const fs::path& dir) {
  static const std::set<std::string> ext{".jpg", ".jpeg", ".tif", ".tiff", ".dng"};
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && ext.count(lowerCopy(e.path().extension().string()))) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool folderHasPhotoGps(const fs::path& dir, std::size_t max_photos) {
  const auto files = photoFiles(dir);
  for (std::size_t i = 0; i < files.size() && i < max_photos; ++i) {
    const fs::path& f = files[i];
    try {
      if (readPhotoMetadata(f).lat_deg) return true;
    } catch (const InputError& e) {
      if (!e.field().empty()) return true;  // metadata there but a field broken: loading it reports which
    }
  }
  return false;
}

TelemetryTrack loadPhotoFolder(const fs::path& dir, const PhotoTrackConfig& cfg) {
  const auto files = photoFiles(dir);
  if (files.empty()) throw InputError("no photos (.jpg, .jpeg, .tif, .tiff, .dng) in the folder", {dir.string(), 0, ""});
  return loadPhotoTrack(files, dir.string(), cfg);
}

TelemetryTrack loadPhotoTrack(const std::vector<fs::path>& photos, const std::string& source, const PhotoTrackConfig& cfg) {
  struct Photo {
    PhotoMetadata m;
    std::string name;
  };
  std::vector<Photo> usable;
  TelemetryInfo info;
  // A drone set to JPEG + RAW writes each shot twice (DJI_0001.JPG, DJI_0001.DNG): the JPEG is
  // the frame gapf decodes, so the RAW twin is not a photo of its own.
  auto isRaw = [](const fs::path& f) { return lowerCopy(f.extension().string()) == ".dng"; };
  auto stemKey = [](const fs::path& f) { return lowerCopy((f.parent_path() / f.stem()).string()); };
  std::map<std::string, std::string> jpeg_of_stem;
  for (const auto& f : photos)
    if (!isRaw(f)) jpeg_of_stem.emplace(stemKey(f), f.filename().string());
  std::size_t not_visible = 0, no_gps = 0;
  std::optional<std::size_t> first_no_gps;  // its entry in info.files_skipped
  auto leaveOutForGps = [&](const std::string& name, const char* why) {
    if (!first_no_gps) first_no_gps = info.files_skipped.size();
    info.files_skipped.emplace_back(name, why);
    ++no_gps;
  };
  for (const auto& f : photos) {
    const std::string name = f.filename().string();
    if (isRaw(f)) {
      const auto twin = jpeg_of_stem.find(stemKey(f));
      if (twin != jpeg_of_stem.end()) {
        info.files_skipped.emplace_back(name, "the RAW twin of " + twin->second + " (the same shot; the JPEG is used)");
        continue;
      }
    }
    PhotoMetadata m = readPhotoMetadata(f);
    if (m.image_source == "InfraredCamera") {
      info.files_skipped.emplace_back(name, "a thermal image (Xmp.drone-dji.ImageSource InfraredCamera): the detector "
                                            "sees visible light; the same shot's visible image is used");
      ++not_visible;
      continue;
    }
    if (!m.lat_deg) {
      leaveOutForGps(name, "no GPS position (Exif.GPSInfo.GPSLatitude / GPSLongitude missing)");
      continue;
    }
    if (*m.lat_deg == 0.0 && *m.lon_deg == 0.0) {
      leaveOutForGps(name, "no GPS fix (Exif.GPSInfo.GPSLatitude / GPSLongitude are 0, 0)");
      continue;
    }
    usable.push_back({std::move(m), name});
  }
  if (not_visible > 0) log::warn("{}: {} thermal photos left out (drone-dji:ImageSource InfraredCamera)", source, not_visible);
  if (first_no_gps) {
    const auto& first = info.files_skipped[*first_no_gps];
    log::warn("{}: {} of {} photos have no GPS position and are left out (first: {}: {})", source, no_gps,
              usable.size() + no_gps, first.first, first.second);
  }
  if (usable.empty() && no_gps == 0 && not_visible > 0)
    throw InputError("every photo is a thermal image (Xmp.drone-dji.ImageSource InfraredCamera): gapf's detector sees visible "
                     "light; give the visible images (the _W / _V / _Z files of the same shots)",
                     {source, 0, "Xmp.drone-dji.ImageSource"});
  if (usable.empty())
    throw InputError("no photo has a GPS position (Exif.GPSInfo.GPSLatitude / GPSLongitude): give the poses in a pose file "
                     "(poses.jsonl beside the photos, or --telemetry) or one pose for every photo with --pose ALT,PITCH,HEADING",
                     {source, 0, "Exif.GPSInfo.GPSLatitude"});

  // Time order: DateTimeOriginal (+ SubSecTimeOriginal) when every photo has it, then the name.
  const bool all_timed = std::all_of(usable.begin(), usable.end(), [](const Photo& p) { return p.m.time_s.has_value(); });
  std::stable_sort(usable.begin(), usable.end(), [&](const Photo& a, const Photo& b) {
    if (all_timed && *a.m.time_s != *b.m.time_s) return *a.m.time_s < *b.m.time_s;
    return a.name < b.name;
  });
  if (all_timed)
    for (std::size_t i = 1; i < usable.size(); ++i) {
      const double gap = *usable[i].m.time_s - *usable[i - 1].m.time_s;
      if (gap > cfg.max_gap_s) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.1f h", gap / 3600.0);
        throw InputError(usable[i - 1].name + " (" + usable[i - 1].m.datetime + ") and " + usable[i].name + " (" + usable[i].m.datetime +
                             ") were taken " + buf + " apart: the folder mixes two flights, whose heights above take-off "
                             "do not share a ground; put each flight in its own folder (a folder of folders is a batch)",
                         {source, 0, "Exif.Photo.DateTimeOriginal"});
      }
    }

  std::vector<FramePose> poses;
  std::map<std::string, int> attitude_kinds;
  int flight_attitude = 0;
  std::optional<double> ground_min, ground_max;
  bool any_relative = false, any_absolute = false;
  const double t0 = all_timed ? *usable.front().m.time_s : 0.0;
  for (std::size_t i = 0; i < usable.size(); ++i) {
    const PhotoMetadata& m = usable[i].m;
    FramePose p;
    p.frame = usable[i].name;
    p.index = static_cast<int>(i);
    p.t = all_timed ? *m.time_s - t0 : static_cast<double>(i);
    Geodetic g;
    g.lat_deg = *m.lat_deg;
    g.lon_deg = *m.lon_deg;
    TelemetryInfo::PhotoSources src;
    src.file = p.frame;
    src.model = m.make.empty() ? m.model : m.make + " " + m.model;
    src.time = m.datetime.empty() ? "none (file name order)" : "DateTimeOriginal " + m.datetime;
    src.position = "EXIF GPSLatitude/GPSLongitude";
    if (m.relative_alt_m && m.absolute_alt_m) {
      src.takeoff_ground_abs_m = *m.absolute_alt_m - *m.relative_alt_m;
      ground_min = std::min(ground_min.value_or(*src.takeoff_ground_abs_m), *src.takeoff_ground_abs_m);
      ground_max = std::max(ground_max.value_or(*src.takeoff_ground_abs_m), *src.takeoff_ground_abs_m);
    }
    if (cfg.altitude_m) {
      g.alt_m = *cfg.altitude_m;
      g.alt_ref = AltitudeRef::RelativeToHome;
      src.altitude = "--altitude";
    } else if (m.relative_alt_m) {
      g.alt_m = *m.relative_alt_m;
      g.alt_ref = AltitudeRef::RelativeToHome;
      src.altitude = "drone-dji:RelativeAltitude (above take-off)";
    } else if (cfg.ground_altitude_given && (m.absolute_alt_m || m.gps_alt_m)) {
      g.alt_m = m.absolute_alt_m ? *m.absolute_alt_m : *m.gps_alt_m;
      g.alt_ref = AltitudeRef::Absolute;
      src.altitude = m.absolute_alt_m ? "drone-dji:AbsoluteAltitude (above sea level)" : "EXIF GPSAltitude (above sea level)";
    } else if (m.absolute_alt_m || m.gps_alt_m) {
      throw InputError("has no height above take-off (Xmp.drone-dji.RelativeAltitude), only an altitude above sea level (" +
                           std::string(m.absolute_alt_m ? "Xmp.drone-dji.AbsoluteAltitude" : "Exif.GPSInfo.GPSAltitude") +
                           "): give the ground's altitude with --home LAT,LON,GROUND_ALT, or the height above the ground with --altitude M",
                       {m.file, 0, "Xmp.drone-dji.RelativeAltitude"});
    } else {
      throw InputError("has no altitude (no Xmp.drone-dji.RelativeAltitude, no Exif.GPSInfo.GPSAltitude): give the height above the "
                       "ground with --altitude M",
                       {m.file, 0, "Exif.GPSInfo.GPSAltitude"});
    }
    any_relative = any_relative || g.alt_ref == AltitudeRef::RelativeToHome;
    any_absolute = any_absolute || g.alt_ref == AltitudeRef::Absolute;
    p.geodetic = g;
    const auto a = photoAttitude(m);
    if (!a)
      throw InputError("has no camera attitude: no drone-dji:Gimbal*Degree (XMP), no DJI MakerNotes CameraPitch/CameraYaw, no flight "
                       "yaw (a phone photo?): give the poses in a pose file (poses.jsonl beside the photos, or --telemetry) or one "
                       "pose for every photo with --pose ALT,PITCH,HEADING",
                       {m.file, 0, "Xmp.drone-dji.GimbalPitchDegree"});
    p.heading_deg = a->yaw_deg;
    p.pitch_deg = a->pitch_deg;
    p.roll_deg = a->roll_deg;
    p.heading_from_telemetry = p.pitch_from_telemetry = true;
    p.heading_source = p.pitch_source = p.roll_source = a->source;
    flight_attitude += a->source == AngleSource::PhotoFlight ? 1 : 0;
    ++attitude_kinds[toString(a->source)];
    src.attitude = a->fields;
    if (const auto cam = photoCamera(m)) {
      p.camera = cam->k;
      p.camera_source = cam->source;
      src.camera = cam->source;
    } else {
      src.camera = "none in the metadata";
    }
    p.source_line = 0;
    info.photos.push_back(std::move(src));
    poses.push_back(std::move(p));
  }
  if (flight_attitude > 0)
    log::warn("{}: {} of {} photos carry no gimbal attitude: their camera is taken as fixed to the airframe (the flight yaw, pitch "
              "and roll, the gimbal level)", source, flight_attitude, poses.size());
  if (ground_min && *ground_max - *ground_min > cfg.takeoff_spread_warn_m)
    log::warn("{}: the photos' take-off ground heights (AbsoluteAltitude - RelativeAltitude) spread over {:.1f} m ({:.1f} to {:.1f}): "
              "two take-offs, or the altitudes drifted; heights above take-off are used as they are", source,
              *ground_max - *ground_min, *ground_min, *ground_max);
  bool increasing = all_timed;
  for (std::size_t i = 1; i < poses.size() && increasing; ++i) increasing = poses[i].t > poses[i - 1].t;
  TelemetryTrack track(source, std::move(poses), increasing);
  info.format = "photo metadata";
  std::string kinds;
  for (const auto& [k, n] : attitude_kinds) kinds += (kinds.empty() ? "" : ", ") + k + " " + std::to_string(n);
  info.dialect = "EXIF GPS + " + kinds;
  info.time_source = all_timed ? "DateTimeOriginal" : "none (file name order)";
  const FramePose& first = track.poses().front();
  info.altitude_ref = first.geodetic->alt_ref;
  info.altitude_field = cfg.altitude_m ? "--altitude" : any_absolute && !any_relative ? "AbsoluteAltitude" : "RelativeAltitude";
  info.blocks_total = static_cast<int>(photos.size());
  track.info = std::move(info);
  return track;
}

}  // namespace gapf::mapping

#pragma GCC diagnostic pop
