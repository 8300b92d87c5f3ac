// gapf-render dji-survey (dji_survey.hpp): a rendered lawnmower survey written as DJI stills.
#include "dji_survey.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/camera.hpp"
#include "gapf/common/log.hpp"
#include "gapf/scene/render.hpp"
#include "gapf/scene/world.hpp"
#include "gapf/scene/world_json.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <nlohmann/json.hpp>
#include <ogr_spatialref.h>
#include <opencv2/imgcodecs.hpp>

// exiv2 0.27's Image::AutoPtr is a std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace gapf::scene {

namespace {

namespace fs = std::filesystem;

// The FC220 (Mavic Pro): 1/2.3" sensor 6.17 mm wide, 4.73 mm lens (mapping/README.md "DJI photos").
constexpr double kSensorWidthMm = 6.17;
constexpr double kFocalMm = 4.73;

std::string dms(double deg) {
  deg = std::abs(deg);
  const int d = static_cast<int>(deg);
  const int m = static_cast<int>((deg - d) * 60.0);
  const long long s = std::llround(((deg - d) * 60.0 - m) * 60.0 * 1e6);
  return std::to_string(d) + "/1 " + std::to_string(m) + "/1 " + std::to_string(s) + "/1000000";
}

std::string signedText(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.*f", decimals, v);
  return buf;
}

double wrap180(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

// The DJI maker-note IFD (ExifTool's DJI table: 0x01 Make, 0x06 Pitch, 0x07 Yaw, 0x08 Roll,
// 0x09 CameraPitch, 0x0a CameraYaw, 0x0b CameraRoll), little-endian, float values inline.
std::vector<Exiv2::byte> makerNoteIfd(const std::map<int, float>& tags) {
  std::vector<Exiv2::byte> b;
  auto u16 = [&](unsigned v) {
    b.push_back(static_cast<Exiv2::byte>(v & 0xff));
    b.push_back(static_cast<Exiv2::byte>((v >> 8) & 0xff));
  };
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<Exiv2::byte>((v >> (8 * i)) & 0xff));
  };
  u16(static_cast<unsigned>(tags.size() + 1));
  u16(0x01), u16(2), u32(4);
  for (char c : {'D', 'J', 'I', '\0'}) b.push_back(static_cast<Exiv2::byte>(c));
  for (const auto& [tag, v] : tags) {
    u16(static_cast<unsigned>(tag)), u16(11), u32(1);
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  u32(0);
  return b;
}

struct Shot {
  std::string name;
  Vec3 p_W;
  double heading_deg;
  int line;
  double time_s;
};

// One JPEG with its metadata, written to a temporary name and renamed into place.
void writePhoto(const fs::path& file, const cv::Mat& bgr, const Shot& s, const DjiSurveyConfig& cfg, double lat, double lon,
                double abs_alt, double px_per_mm, bool xmp_variant) {
  std::vector<uchar> jpg;
  if (!cv::imencode(".jpg", bgr, jpg, {cv::IMWRITE_JPEG_QUALITY, 92})) throw std::runtime_error("cannot encode " + file.string());
  const fs::path tmp = file.parent_path() / ("." + file.filename().string() + ".tmp");
  writeFileAtomically(tmp, std::string(jpg.begin(), jpg.end()));
  auto image = Exiv2::ImageFactory::open(tmp.string());
  image->readMetadata();
  Exiv2::ExifData exif;
  exif["Exif.Image.Make"] = "DJI";
  exif["Exif.Image.Model"] = "FC220";
  const long long t = std::llround(std::floor(s.time_s));
  const int cs = static_cast<int>(std::llround((s.time_s - std::floor(s.time_s)) * 100.0)) % 100;
  char when[96];
  std::snprintf(when, sizeof when, "2024:05:01 %02lld:%02lld:%02lld", 10 + t / 3600, (t / 60) % 60, t % 60);
  exif["Exif.Photo.DateTimeOriginal"] = std::string(when);
  char sub[8];
  std::snprintf(sub, sizeof sub, "%02d", cs);
  exif["Exif.Photo.SubSecTimeOriginal"] = std::string(sub);
  exif["Exif.GPSInfo.GPSLatitudeRef"] = lat < 0 ? "S" : "N";
  exif["Exif.GPSInfo.GPSLatitude"] = dms(lat);
  exif["Exif.GPSInfo.GPSLongitudeRef"] = lon < 0 ? "W" : "E";
  exif["Exif.GPSInfo.GPSLongitude"] = dms(lon);
  exif["Exif.GPSInfo.GPSAltitudeRef"] = abs_alt < 0 ? "1" : "0";
  exif["Exif.GPSInfo.GPSAltitude"] = std::to_string(std::llround(std::abs(abs_alt) * 1000.0)) + "/1000";
  exif["Exif.Photo.FocalLength"] = "473/100";
  exif["Exif.Photo.FocalLengthIn35mmFilm"] = "26";
  exif["Exif.Photo.FocalPlaneXResolution"] = std::to_string(std::llround(px_per_mm * 1000.0)) + "/1000";
  exif["Exif.Photo.FocalPlaneYResolution"] = std::to_string(std::llround(px_per_mm * 1000.0)) + "/1000";
  exif["Exif.Photo.FocalPlaneResolutionUnit"] = "4";  // mm
  Exiv2::XmpData xmp;
  const double heading = wrap180(s.heading_deg);
  if (xmp_variant) {
    double yaw = heading, roll = 0.0;
    if (cfg.gimbal_lock_pairs && s.line % 2 == 1) {  // straight down yaw and roll turn about one axis
      yaw = wrap180(heading + 100.0);
      roll = -100.0;
    }
    xmp["Xmp.drone-dji.AbsoluteAltitude"] = signedText(abs_alt, 3);
    xmp["Xmp.drone-dji.RelativeAltitude"] = signedText(s.p_W.z(), 3);
    xmp["Xmp.drone-dji.GimbalRollDegree"] = signedText(roll, 2);
    xmp["Xmp.drone-dji.GimbalYawDegree"] = signedText(yaw, 2);
    xmp["Xmp.drone-dji.GimbalPitchDegree"] = signedText(-90.0, 2);
    xmp["Xmp.drone-dji.FlightRollDegree"] = signedText(0.0, 2);
    xmp["Xmp.drone-dji.FlightYawDegree"] = signedText(heading, 2);
    xmp["Xmp.drone-dji.FlightPitchDegree"] = signedText(0.0, 2);
  } else {
    const auto ifd = makerNoteIfd({{0x06, 0.f}, {0x07, static_cast<float>(heading)}, {0x08, 0.f},
                                   {0x09, -90.f}, {0x0a, static_cast<float>(heading)}, {0x0b, 0.f}});
    Exiv2::DataValue v(Exiv2::undefined);
    v.read(ifd.data(), static_cast<long>(ifd.size()));
    exif.add(Exiv2::ExifKey("Exif.Photo.MakerNote"), &v);
  }
  image->setExifData(exif);
  image->setXmpData(xmp);
  image->writeMetadata();
  fs::rename(tmp, file);
}

// Objects stand on the sloped ground: trees, poles, signs and cars at the ground under their
// base, a building at its footprint's lowest corner (its uphill side goes into the slope).
void placeOnGround(SceneWorld& w) {
  for (auto& t : w.trees) t.base_W.z() = w.groundHeight(t.base_W.x(), t.base_W.y());
  for (auto& p : w.poles) p.base_W.z() = w.groundHeight(p.base_W.x(), p.base_W.y());
  for (auto& s : w.signs) s.base_W.z() = w.groundHeight(s.base_W.x(), s.base_W.y());
  for (auto& c : w.cars) c.centre_W.z() = w.groundHeight(c.centre_W.x(), c.centre_W.y());
  for (auto& b : w.buildings) {
    double low = 1e300;
    for (int i = 0; i < 4; ++i)
      low = std::min(low, w.groundHeight(b.centre_W.x() + ((i & 1) ? 0.5 : -0.5) * b.size_x, b.centre_W.y() + ((i & 2) ? 0.5 : -0.5) * b.size_y));
    b.centre_W.z() = low;
  }
  double top = 0.0;
  for (const auto& o : toObstacles(w)) top = std::max(top, o.bounds().max.z());
  w.area.max.z() = std::max(w.area.max.z(), std::ceil(top + 2.0));
}

// The ground as a DEM: a GeoTIFF in the UTM zone of the home point (so a reader must transform
// from WGS84), Float32 heights above sea level at the pixel centres, written with GDAL.
void writeDem(const fs::path& file, const SceneWorld& w, const GeographicLib::LocalCartesian& local, const DjiSurveyConfig& cfg,
              double half_m) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  const int zone = static_cast<int>(std::floor((cfg.home_lon + 180.0) / 6.0)) + 1;
  OGRSpatialReference utm, wgs84;
  if (utm.importFromEPSG((cfg.home_lat >= 0 ? 32600 : 32700) + zone) != OGRERR_NONE) throw std::runtime_error("dji-survey: no UTM CRS");
  wgs84.SetWellKnownGeogCS("WGS84");
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_utm(OGRCreateCoordinateTransformation(&wgs84, &utm));
  std::unique_ptr<OGRCoordinateTransformation> to_wgs(OGRCreateCoordinateTransformation(&utm, &wgs84));
  if (!to_utm || !to_wgs) throw std::runtime_error("dji-survey: no WGS84 <-> UTM transformation");
  double e0 = cfg.home_lon, n0 = cfg.home_lat;
  to_utm->Transform(1, &e0, &n0);
  const double px = cfg.dem_pixel_m;
  const double west = std::floor((e0 - half_m) / px) * px, north = std::ceil((n0 + half_m) / px) * px;
  const int n = static_cast<int>(std::ceil(2.0 * half_m / px)) + 2;
  std::vector<float> z(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double lon = west + (i + 0.5) * px, lat = north - (j + 0.5) * px;
      to_wgs->Transform(1, &lon, &lat);
      double x = 0, y = 0, h = 0;
      local.Forward(lat, lon, cfg.ground_alt_m, x, y, h);
      z[static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)] =
          static_cast<float>(cfg.ground_alt_m + w.groundHeight(x, y));
    }
  const fs::path tmp = file.parent_path() / ("." + file.filename().string() + ".tmp");
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!drv) throw std::runtime_error("dji-survey: GDAL has no GTiff driver");
  GDALDataset* ds = drv->Create(tmp.string().c_str(), n, n, 1, GDT_Float32, nullptr);
  if (!ds) throw std::runtime_error("dji-survey: cannot create " + tmp.string() + ": " + CPLGetLastErrorMsg());
  double gt[6] = {west, px, 0.0, north, 0.0, -px};
  ds->SetGeoTransform(gt);
  ds->SetSpatialRef(&utm);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(-9999.0);
  const CPLErr err = band->RasterIO(GF_Write, 0, 0, n, n, z.data(), n, n, GDT_Float32, 0, 0);
  GDALClose(ds);
  if (err != CE_None) throw std::runtime_error("dji-survey: cannot write " + tmp.string());
  fs::rename(tmp, file);
}

}  // namespace

void writeDjiSurvey(const DjiSurveyConfig& cfg) {
  if (!(cfg.altitude_m > 0) || !(cfg.area_m > 0) || cfg.width < 16 || cfg.height < 16 || !(cfg.forward_overlap >= 0 && cfg.forward_overlap < 1) ||
      !(cfg.side_overlap >= 0 && cfg.side_overlap < 1))
    throw std::invalid_argument("dji-survey: altitude, area and size must be positive, overlaps in [0, 1)");
  Exiv2::XmpParser::initialize();
  Exiv2::XmpProperties::registerNs("http://www.dji.com/drone-dji/1.0/", "drone-dji");

  WorldGenConfig wc;
  wc.size_x = wc.size_y = cfg.area_m;
  wc.min_buildings = 5, wc.max_buildings = 9;
  wc.building_size_min = 8.0, wc.building_size_max = 24.0;
  wc.building_height_min = cfg.building_height_min_m, wc.building_height_max = cfg.building_height_max_m;
  wc.min_trees = 12, wc.max_trees = 30;
  SceneWorld world = generateWorld(wc, cfg.seed);
  if (cfg.slope_percent != 0.0) {
    const double a = cfg.slope_azimuth_deg * M_PI / 180.0;
    world.ground_slope = 0.01 * cfg.slope_percent * Eigen::Vector2d(std::sin(a), std::cos(a));
    placeOnGround(world);
  }

  // The camera as its EXIF says: 4.73 mm x the focal-plane resolution (rounded as it is written).
  const double px_per_mm = std::llround(cfg.width / kSensorWidthMm * 1000.0) / 1000.0;
  CameraIntrinsics K;
  K.width = cfg.width;
  K.height = cfg.height;
  K.fx = K.fy = kFocalMm * px_per_mm / 1.0;
  K.cx = 0.5 * cfg.width;
  K.cy = 0.5 * cfg.height;

  // Lawnmower: lines along north-south, alternately flown north and south; the image's width lies
  // across the line.
  const double across = cfg.altitude_m * cfg.width / K.fx, along = cfg.altitude_m * cfg.height / K.fy;
  const double line_step = across * (1.0 - cfg.side_overlap), shot_step = along * (1.0 - cfg.forward_overlap);
  const int lines = static_cast<int>(std::ceil(cfg.area_m / line_step)) + 1;
  const int shots = static_cast<int>(std::ceil(cfg.area_m / shot_step)) + 1;
  std::vector<Shot> plan;
  double t = 0.0;
  for (int l = 0; l < lines; ++l) {
    const double x = (l - 0.5 * (lines - 1)) * line_step;
    for (int k = 0; k < shots; ++k) {
      const int j = l % 2 == 0 ? k : shots - 1 - k;
      const double y = (j - 0.5 * (shots - 1)) * shot_step;
      char name[32];
      std::snprintf(name, sizeof name, "DJI_%04zu.JPG", plan.size() + 1);
      plan.push_back({name, Vec3(x, y, cfg.altitude_m), l % 2 == 0 ? 0.0 : 180.0, l, t});
      t += 2.5;  // a photo every 2.5 s (about 10 m/s)
    }
    t += 8.0;  // the turn
  }

  const fs::path photos = cfg.out / "photos", notes = cfg.out / "photos-makernotes", truth = cfg.out / "truth";
  for (const auto& d : {photos, notes, truth}) fs::create_directories(d);
  const GeographicLib::LocalCartesian local(cfg.home_lat, cfg.home_lon, cfg.ground_alt_m);
  RenderConfig rc;
  rc.threads = cfg.threads;
  std::string poses, boxes;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Shot& s = plan[i];
    const RenderedFrame r = render(world, K, cameraPose(s.p_W, s.heading_deg, -90.0, 0.0), rc, deriveSeed(cfg.seed, i));
    nlohmann::json jb = nlohmann::json::array();
    for (const GtBox& b : r.boxes)
      jb.push_back({{"id", b.object_id}, {"class", std::string(toString(b.cls))},
                    {"box", {b.box_px.x, b.box_px.y, b.box_px.x + b.box_px.width, b.box_px.y + b.box_px.height}}});
    boxes += nlohmann::json{{"frame", s.name}, {"boxes", jb}}.dump() + "\n";
    double lat = 0, lon = 0, h = 0;
    local.Reverse(s.p_W.x(), s.p_W.y(), s.p_W.z(), lat, lon, h);
    writePhoto(photos / s.name, r.bgr, s, cfg, lat, lon, h, px_per_mm, true);
    writePhoto(notes / s.name, r.bgr, s, cfg, lat, lon, h, px_per_mm, false);
    poses += nlohmann::json{{"frame", s.name}, {"t", s.time_s}, {"enu", {s.p_W.x(), s.p_W.y(), s.p_W.z()}}, {"heading_deg", s.heading_deg},
                            {"pitch_deg", -90.0}, {"roll_deg", 0.0}, {"lat", lat}, {"lon", lon}, {"alt", h}}
                 .dump() + "\n";
  }
  saveWorld(truth / "world.json", world);
  writeFileAtomically(truth / "poses.jsonl", poses);
  writeFileAtomically(truth / "boxes.jsonl", boxes);
  // The DEM covers every foot ray the lifter keeps: the area, the footprint's reach and a margin.
  const double dem_half = 0.5 * cfg.area_m + 0.5 * std::hypot(across, along) + 30.0;
  if (cfg.slope_percent != 0.0) writeDem(cfg.out / "dem.tif", world, local, cfg, dem_half);
  const nlohmann::json survey = {
      {"seed", cfg.seed}, {"area_m", cfg.area_m}, {"altitude_m", cfg.altitude_m}, {"forward_overlap", cfg.forward_overlap},
      {"side_overlap", cfg.side_overlap}, {"lines", lines}, {"photos_per_line", shots}, {"line_spacing_m", line_step},
      {"photo_spacing_m", shot_step}, {"home", {{"lat", cfg.home_lat}, {"lon", cfg.home_lon}, {"alt", cfg.ground_alt_m}}},
      {"camera", {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"model", "FC220"}}},
      {"gimbal_lock_pairs", cfg.gimbal_lock_pairs},
      {"ground_slope", {world.ground_slope.x(), world.ground_slope.y()}}};
  writeFileAtomically(truth / "survey.json", survey.dump(2) + "\n");
  log::info("dji-survey: {} photos ({} lines x {}) over {} buildings, {} trees -> {}", plan.size(), lines, shots, world.buildings.size(),
            world.trees.size(), cfg.out.string());
}

void addDjiSurveyCommand(CLI::App& app, DjiSurveyConfig& c) {
  auto* cmd = app.add_subcommand("dji-survey", "A lawnmower photo survey written as DJI stills (XMP, and a MakerNotes-only copy), truth apart");
  cmd->add_option("--out", c.out, "output directory")->required();
  cmd->add_option("--seed", c.seed, "seed of the world")->capture_default_str();
  cmd->add_option("--area", c.area_m, "side of the square survey area [m]")->capture_default_str();
  cmd->add_option("--altitude", c.altitude_m, "flight height above the take-off ground [m]")->capture_default_str();
  cmd->add_option("--forward-overlap", c.forward_overlap)->capture_default_str();
  cmd->add_option("--side-overlap", c.side_overlap)->capture_default_str();
  cmd->add_option("--width", c.width)->capture_default_str();
  cmd->add_option("--height", c.height)->capture_default_str();
  cmd->add_option("--threads", c.threads, "shading threads per frame (output does not depend on it)")->capture_default_str();
  cmd->add_option("--slope", c.slope_percent, "sloped ground rising by this many per cent (also writes OUT/dem.tif)")->capture_default_str();
  cmd->add_option("--slope-azimuth", c.slope_azimuth_deg, "direction the ground rises to [deg, clockwise from north]")->capture_default_str();
  cmd->callback([&c] { writeDjiSurvey(c); });
}

}  // namespace gapf::scene

#pragma GCC diagnostic pop
