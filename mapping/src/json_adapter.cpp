// The mapping module's one JSON adapter: camera files, pose-file JSON lines, mapping config.
// Algorithms never see JSON.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/mapping/json_adapter.hpp"
#include "gapf/mapping/params.hpp"
#include "gapf/world/obstacle_json.hpp"
#include "pose_record.hpp"
#include "text_util.hpp"

#include "gapf/common/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <stdexcept>
#include <string>

namespace gapf::mapping {

using nlohmann::json;

namespace {

// `where` is "file:line" (a pose file's JSON line: the error carries both), or a file with a
// field path ("m.json: lift"), kept as the message's prefix.
[[noreturn]] void fail(const std::string& where, const std::string& what) {
  const std::size_t colon = where.rfind(':');
  if (colon != std::string::npos && colon + 1 < where.size() &&
      where.find_first_not_of("0123456789", colon + 1) == std::string::npos)
    throw detail::inputErrorAt(where, what);
  throw InputError(where + ": " + what);
}

double number(const json& j, const char* key, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_number()) fail(where, std::string("\"") + key + "\" must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(where, std::string("\"") + key + "\" is not a finite number");
  return x;
}

std::optional<double> optNumber(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
  return number(j, key, where);
}

json parseObject(std::string_view text, const std::string& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    fail(where, std::string("invalid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(where, "expected a JSON object");
  return j;
}

}  // namespace

// ---- camera ---------------------------------------------------------------------------------

namespace {

std::string shortNumber(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// OpenCV's distortion model (k1, k2, p1, p2, k3) on normalised image coordinates.
Eigen::Vector2d distortNormalised(const std::array<double, 5>& d, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  return {x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x),
          y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y};
}

}  // namespace

void checkCameraPlausible(const CameraIntrinsics& k, const std::string& where) {
  // A field of view outside [kMinFovDeg, kMaxFovDeg] is a focal length in the wrong unit (mm
  // for px, or a typo): every ray would be parallel, and the frames would observe nothing.
  constexpr double kMinFovDeg = 0.5, kMaxFovDeg = 179.0;
  const double hfov = 2.0 * std::atan(0.5 * k.width / k.fx) * 180.0 / M_PI;
  const double vfov = 2.0 * std::atan(0.5 * k.height / k.fy) * 180.0 / M_PI;
  for (const auto& [fov, name, f] : {std::tuple{hfov, "fx", k.fx}, {vfov, "fy", k.fy}})
    if (!(fov >= kMinFovDeg && fov <= kMaxFovDeg))
      fail(where, "\"" + std::string(name) + "\" = " + shortNumber("%g", f) + " px gives a field of view of " +
                      shortNumber("%.3g", fov) + " deg, outside [0.5, 179] deg");
  if (!hasDistortion(k)) return;
  // The distortion must be one-to-one over the image: the Jacobian of the distortion map keeps
  // its sign (positive) on a grid over the frame, or undistortion has no unique answer there.
  constexpr int kGrid = 24;
  // And it must stay a lens correction: no point of the frame moved by more than half the
  // distance from the principal point to the farthest corner (Brown-Conrady fits of real
  // lenses, wide angle included, move the corners by a few tenths of that).
  double reach = 0.0;
  for (const double u : {0.0, double(k.width)})
    for (const double v : {0.0, double(k.height)}) reach = std::max(reach, std::hypot((u - k.cx) / k.fx, (v - k.cy) / k.fy));
  for (int iy = 0; iy <= kGrid; ++iy)
    for (int ix = 0; ix <= kGrid; ++ix) {
      const double u = k.width * ix / double(kGrid), v = k.height * iy / double(kGrid);
      const double x = (u - k.cx) / k.fx, y = (v - k.cy) / k.fy;
      const Eigen::Vector2d moved = distortNormalised(k.distortion, x, y) - Eigen::Vector2d(x, y);
      if (!(moved.norm() <= 0.5 * reach))
        fail(where, "\"distortion\" moves pixel (" + shortNumber("%.0f", u) + ", " + shortNumber("%.0f", v) + ") by " +
                        shortNumber("%.3g", std::hypot(moved.x() * k.fx, moved.y() * k.fy)) +
                        " px, more than half the image's centre-to-corner distance: not a lens correction; check the "
                        "coefficients and their order [k1, k2, p1, p2, k3]");
      const double h = 1e-6 * (1.0 + std::hypot(x, y));
      const Eigen::Vector2d dx = (distortNormalised(k.distortion, x + h, y) - distortNormalised(k.distortion, x - h, y)) / (2 * h);
      const Eigen::Vector2d dy = (distortNormalised(k.distortion, x, y + h) - distortNormalised(k.distortion, x, y - h)) / (2 * h);
      const double det = dx.x() * dy.y() - dx.y() * dy.x();
      if (!(det > 0.0))
        fail(where, "\"distortion\" is not monotonic over the image: it folds near pixel (" + shortNumber("%.0f", u) + ", " + shortNumber("%.0f", v) +
                        "); check the coefficients and their order [k1, k2, p1, p2, k3]");
    }
}

CameraIntrinsics parseCameraJson(std::string_view text, std::string_view source) {
  const std::string where(source);
  const json j = parseObject(text, where);
  for (const char* key : {"width", "height"}) {
    if (!j.contains(key)) fail(where, std::string("missing \"") + key + "\"");
    if (!j.at(key).is_number_integer() || j.at(key).get<long long>() <= 0)
      fail(where, std::string("\"") + key + "\" must be a positive integer");
  }
  const int width = j.at("width").get<int>();
  const int height = j.at("height").get<int>();
  CameraIntrinsics k;
  if (j.contains("fx") || j.contains("fy")) {
    if (!j.contains("fx") || !j.contains("fy")) fail(where, "give both \"fx\" and \"fy\"");
    if (j.contains("hfov_deg")) fail(where, "give either \"fx\"/\"fy\" or \"hfov_deg\", not both");
    k.width = width;
    k.height = height;
    k.fx = number(j, "fx", where);
    k.fy = number(j, "fy", where);
    k.cx = 0.5 * width;
    k.cy = 0.5 * height;
  } else if (j.contains("hfov_deg")) {
    const double hfov = number(j, "hfov_deg", where);
    if (!(hfov > 0.0 && hfov < 180.0)) fail(where, "\"hfov_deg\" must be in (0, 180)");
    k = CameraIntrinsics::fromHorizontalFov(width, height, hfov);
  } else {
    fail(where, "missing \"fx\"/\"fy\" or \"hfov_deg\"");
  }
  if (auto cx = optNumber(j, "cx", where)) k.cx = *cx;
  if (auto cy = optNumber(j, "cy", where)) k.cy = *cy;
  if (j.contains("distortion") && !j.at("distortion").is_null()) {
    const json& d = j.at("distortion");
    if (!d.is_array() || d.size() < 4 || d.size() > 5)
      fail(where, "\"distortion\" must be [k1, k2, p1, p2] or [k1, k2, p1, p2, k3]");
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_number() || !std::isfinite(d[i].get<double>()))
        fail(where, "\"distortion\"[" + std::to_string(i) + "] must be a finite number");
      k.distortion[i] = d[i].get<double>();
    }
  }
  try {
    k.validate();
  } catch (const std::exception& e) {  // common's intrinsics checks
    fail(where, e.what());
  }
  checkCameraPlausible(k, where);
  return k;
}

CameraIntrinsics loadCameraFile(const std::filesystem::path& path) {
  const std::string text = readFile(path, "camera file");
  return parseCameraJson(text, path.string());
}

// ---- pose-file JSON lines -------------------------------------------------------------------

namespace detail {

PoseRecord parsePoseJsonLine(std::string_view line, const std::string& where) {
  const json j = parseObject(line, where);
  PoseRecord r;
  if (j.contains("frame")) {
    if (!j.at("frame").is_string() || j.at("frame").get<std::string>().empty())
      fail(where, "\"frame\" must be a non-empty file name");
    r.frame = j.at("frame").get<std::string>();
  }
  if (j.contains("index")) {
    if (!j.at("index").is_number_integer() || j.at("index").get<long long>() < 0)
      fail(where, "\"index\" must be a non-negative integer");
    r.index = j.at("index").get<long long>();
  }
  r.t = optNumber(j, "t", where);
  if (j.contains("enu")) {
    const json& e = j.at("enu");
    if (!e.is_array() || e.size() != 3) fail(where, "\"enu\" must be [x, y, z]");
    Vec3 p;
    for (int i = 0; i < 3; ++i) {
      if (!e[i].is_number() || !std::isfinite(e[i].get<double>()))
        fail(where, "\"enu\"[" + std::to_string(i) + "] must be a finite number");
      p[i] = e[i].get<double>();
    }
    r.enu = p;
  }
  r.lat = optNumber(j, "lat", where);
  r.lon = optNumber(j, "lon", where);
  r.rel_alt = optNumber(j, "rel_alt", where);
  if (j.contains("alt") && j.contains("abs_alt")) fail(where, "give \"alt\" or \"abs_alt\", not both");
  r.abs_alt = optNumber(j, j.contains("alt") ? "alt" : "abs_alt", where);
  r.heading = optNumber(j, "heading_deg", where);
  r.pitch = optNumber(j, "pitch_deg", where);
  r.roll = optNumber(j, "roll_deg", where);
  return r;
}

}  // namespace detail

// ---- mapping config -------------------------------------------------------------------------

MappingConfig parseMappingConfig(std::string_view text, std::string_view source) {
  const std::string where(source);
  MappingConfig c;
  readParams(parseObject(text, where), where, "", c);  // the declarations of params.cpp
  c.srt.defaults = c.attitude;
  c.resolve.default_heading_deg = c.attitude.heading_deg;
  return c;
}

MappingConfig loadMappingConfig(const std::filesystem::path& path) {
  const std::string text = readFile(path, "mapping config");
  return parseMappingConfig(text, path.string());
}

// ---- results ----------------------------------------------------------------------------------

json fusedObstacleJson(const FusedObstacle& f, const std::optional<GeoFrame>& geo, const Inflation* inflation) {
  json j = world::obstacleJson(f.obstacle, f.threat_distance);
  j["observations"] = f.observations;
  j["first_frame"] = f.first_frame;
  j["last_frame"] = f.last_frame;
  j["position_spread_m"] = f.position_spread_m;
  j["height_measured"] = f.height_measured;
  j["height_source"] = f.height_source;
  if (geo) {
    const Geodetic g = geo->toGeodetic(f.obstacle.p_W);
    j["wgs84"] = {{"lat", g.lat_deg}, {"lon", g.lon_deg}, {"rel_alt", g.alt_m}};
  }
  const ObstacleUncertainty& u = f.uncertainty;
  const Eigen::Matrix2d& C = u.position_cov_m2;
  j["uncertainty"] = {{"position_cov_m2", {{C(0, 0), C(0, 1)}, {C(1, 0), C(1, 1)}}},
                      {"sigma_h_m", u.sigma_h_m},
                      {"sigma_v_m", u.sigma_v_m},
                      {"height_bounds_m", {u.height_lower_m, u.height_upper_m}},
                      {"top_bounds_z_m", {u.foot_z_m + u.height_lower_m, u.foot_z_m + u.height_upper_m}}};
  if (inflation)
    j["inflation"] = {{"k", inflation->k},
                      {"horizontal_m", inflation->horizontal_m},
                      {"top_raise_m", inflation->top_raise_m},
                      {"reduced", inflation->reduced}};
  return j;
}

json fusedObstaclesJson(const std::vector<FusedObstacle>& fused, const std::optional<GeoFrame>& geo,
                        const std::vector<Inflation>* inflation) {
  if (inflation && inflation->size() != fused.size())
    throw InputError("fusedObstaclesJson: one inflation per obstacle expected");
  json a = json::array();
  for (std::size_t i = 0; i < fused.size(); ++i)
    a.push_back(fusedObstacleJson(fused[i], geo, inflation ? &(*inflation)[i] : nullptr));
  return a;
}

}  // namespace gapf::mapping
