#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "gapf/common/log.hpp"
#include "text_util.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace gapf::mapping {

namespace {

std::string baseName(std::string_view name) {
  return std::filesystem::path(std::string(name)).filename().string();
}

// Shortest signed difference b - a in degrees, in (-180, 180].
double angleDiff(double a, double b) {
  double d = std::fmod(b - a, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

double wrap360(double a) {
  double w = std::fmod(a, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}

// Linear between a and b at s in [0, 1] (heading along the shorter arc); the other fields from
// the nearer one.
FramePose blend(const FramePose& a, const FramePose& b, double s) {
  FramePose p = s < 0.5 ? a : b;
  p.t = a.t + s * (b.t - a.t);
  if (a.p_W && b.p_W) p.p_W = (1.0 - s) * *a.p_W + s * *b.p_W;
  if (a.geodetic && b.geodetic && a.geodetic->alt_ref == b.geodetic->alt_ref) {
    Geodetic g = *a.geodetic;
    g.lat_deg += s * (b.geodetic->lat_deg - a.geodetic->lat_deg);
    g.lon_deg += s * (b.geodetic->lon_deg - a.geodetic->lon_deg);
    g.alt_m += s * (b.geodetic->alt_m - a.geodetic->alt_m);
    p.geodetic = g;
  }
  p.heading_deg = wrap360(a.heading_deg + s * angleDiff(a.heading_deg, b.heading_deg));
  p.pitch_deg = a.pitch_deg + s * (b.pitch_deg - a.pitch_deg);
  p.roll_deg = a.roll_deg + s * (b.roll_deg - a.roll_deg);
  return p;
}

}  // namespace

const char* toString(AngleSource s) {
  switch (s) {
    case AngleSource::File: return "pose file";
    case AngleSource::Gimbal: return "gimbal";
    case AngleSource::Aircraft: return "aircraft yaw (F.PRY)";
    case AngleSource::Given: return "--pose";
    case AngleSource::Track: return "direction of flight";
    case AngleSource::Default: return "default";
    case AngleSource::PhotoGimbal: return "XMP gimbal";
    case AngleSource::PhotoMakerNotes: return "MakerNotes camera";
    case AngleSource::PhotoFlight: return "flight attitude (gimbal assumed level)";
  }
  return "default";
}

TelemetryTrack::TelemetryTrack(std::string source, std::vector<FramePose> poses, bool has_time)
    : source_(std::move(source)), poses_(std::move(poses)), has_time_(has_time) {
  if (has_time_) {
    for (std::size_t i = 1; i < poses_.size(); ++i) {
      if (!(poses_[i].t > poses_[i - 1].t))
        throw InputError(source_ + ":" + std::to_string(poses_[i].source_line) +
                                    ": time " + std::to_string(poses_[i].t) +
                                    " s is not after the previous entry's");
    }
  }
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    if (!poses_[i].frame.empty()) by_frame_.emplace(baseName(poses_[i].frame), i);  // keeps the first
    by_index_.emplace(poses_[i].index, i);
  }
}

TelemetryTrack TelemetryTrack::fixed(const FixedPose& f) {
  if (!std::isfinite(f.altitude_m) || !(f.altitude_m > 0.0))
    throw InputError("fixed pose: altitude must be a positive number of metres");
  if (!std::isfinite(f.pitch_deg) || f.pitch_deg < -90.0 || f.pitch_deg > 90.0)
    throw InputError("fixed pose: pitch must be in [-90, 90] degrees");
  if (!std::isfinite(f.heading_deg) || !std::isfinite(f.roll_deg))
    throw InputError("fixed pose: heading and roll must be finite");
  FramePose p;
  p.index = 0;
  p.p_W = Vec3(0.0, 0.0, f.altitude_m);
  p.heading_deg = f.heading_deg;
  p.pitch_deg = f.pitch_deg;
  p.roll_deg = f.roll_deg;
  p.heading_from_telemetry = p.pitch_from_telemetry = true;  // given by the user
  p.heading_source = p.pitch_source = p.roll_source = AngleSource::Given;
  TelemetryTrack t("fixed pose", {p}, false);
  t.fixed_ = true;
  return t;
}

std::optional<FramePose> TelemetryTrack::findFrame(std::string_view name) const {
  if (fixed_) {
    FramePose p = poses_.front();
    p.frame = std::string(name);
    return p;
  }
  const auto it = by_frame_.find(baseName(name));
  if (it == by_frame_.end()) return std::nullopt;
  return poses_[it->second];
}

std::optional<FramePose> TelemetryTrack::findIndex(int index) const {
  if (fixed_) {
    FramePose p = poses_.front();
    p.index = index;
    return p;
  }
  if (const auto it = by_index_.find(index); it != by_index_.end()) return poses_[it->second];
  // A skipped SRT block between two good ones: interpolated (in time when it has one).
  const auto skipped = std::find_if(info.skipped.begin(), info.skipped.end(),
                                    [&](const SkippedBlock& b) { return b.number == index; });
  if (skipped == info.skipped.end()) return std::nullopt;
  const FramePose* before = nullptr;
  const FramePose* after = nullptr;
  for (const auto& p : poses_) {
    if (p.index < index && (!before || p.index > before->index)) before = &p;
    if (p.index > index && (!after || p.index < after->index)) after = &p;
  }
  if (!before || !after) return std::nullopt;
  double s = static_cast<double>(index - before->index) / static_cast<double>(after->index - before->index);
  if (has_time_ && skipped->t && after->t > before->t) s = std::clamp((*skipped->t - before->t) / (after->t - before->t), 0.0, 1.0);
  FramePose p = blend(*before, *after, s);
  p.index = index;
  p.source_line = skipped->line;
  p.interpolated = true;
  return p;
}

std::optional<FramePose> TelemetryTrack::atTime(double t, double tolerance_s) const {
  if (fixed_) {
    FramePose p = poses_.front();
    p.t = t;
    return p;
  }
  if (!has_time_ || poses_.empty() || !std::isfinite(t)) return std::nullopt;
  if (t < poses_.front().t - tolerance_s || t > poses_.back().t + tolerance_s) return std::nullopt;
  auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                             [](double v, const FramePose& p) { return v < p.t; });
  if (it == poses_.begin()) return poses_.front();
  if (it == poses_.end()) return poses_.back();
  const FramePose& a = *(it - 1);
  const FramePose& b = *it;
  FramePose p = blend(a, b, (t - a.t) / (b.t - a.t));
  p.t = t;
  // Between two blocks with skipped ones in between: the gap is bridged.
  p.interpolated = a.index >= 0 && b.index > a.index + 1 &&
                   std::any_of(info.skipped.begin(), info.skipped.end(),
                               [&](const SkippedBlock& k) { return k.number > a.index && k.number < b.index; });
  return p;
}

std::optional<FramePose> TelemetryTrack::forVideoFrame(int i, double fps, double tolerance_s) const {
  if (!(fps > 0.0)) throw InputError("video frame rate must be positive");
  auto p = atTime(i / fps, tolerance_s);
  if (p) p->index = i;
  return p;
}

FramePose TelemetryTrack::frame(std::string_view name) const {
  if (auto p = findFrame(name)) return *p;
  throw InputError(source_ + ": no pose for frame \"" + std::string(name) + "\"");
}

FramePose TelemetryTrack::videoFrame(int i, double fps) const {
  if (!has_time_ && !fixed_)
    throw InputError(source_ + ": has no times, so video frames cannot be matched to it");
  if (auto p = forVideoFrame(i, fps)) return *p;
  throw InputError(source_ + ": no pose for video frame " + std::to_string(i) + " (t = " +
                              std::to_string(i / fps) + " s is outside the telemetry's time span)");
}

void TelemetryTrack::resolve(const std::optional<GeoFrame>& geo, const ResolveConfig& cfg) {
  for (auto& p : poses_) {
    if (p.p_W) continue;
    if (!p.geodetic)
      throw InputError(source_ + ":" + std::to_string(p.source_line) + ": pose has no position");
    if (!geo)
      throw InputError(source_ + ":" + std::to_string(p.source_line) +
                                  ": geodetic position but no geodetic origin for W");
    try {
      p.p_W = geo->toEnu(*p.geodetic);
    } catch (const InputError& e) {
      throw InputError(source_ + ":" + std::to_string(p.source_line) + ": " + e.what());
    }
  }
  if (!cfg.heading_from_track || fixed_) return;
  // Course over ground: from this pose to the next one at least min_displacement away (or from
  // the previous one at the end of the track). The camera is assumed to face the flight direction.
  const double dmin = cfg.track_min_displacement_m;
  int derived = 0;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    FramePose& p = poses_[i];
    if (p.heading_from_telemetry) continue;
    std::optional<Eigen::Vector2d> dir;
    for (std::size_t j = i + 1; j < poses_.size() && !dir; ++j) {
      const Eigen::Vector2d d = (*poses_[j].p_W - *p.p_W).head<2>();
      if (d.norm() >= dmin) dir = d;
    }
    for (std::size_t j = i; j-- > 0 && !dir;) {
      const Eigen::Vector2d d = (*p.p_W - *poses_[j].p_W).head<2>();
      if (d.norm() >= dmin) dir = d;
    }
    if (dir) {
      p.heading_deg = wrap360(std::atan2(dir->x(), dir->y()) * 180.0 / M_PI);  // clockwise from north
      p.heading_source = AngleSource::Track;
      ++derived;
    } else {
      p.heading_deg = cfg.default_heading_deg;
    }
  }
  if (derived > 0) log::debug("{}: heading of {} poses from the direction of flight", source_, derived);
}

std::optional<GeoFrame> geoFrameFor(const TelemetryTrack& track, const std::optional<HomePoint>& home,
                     double first_pose_height_agl_m) {
  const FramePose* first_geo = nullptr;
  bool any_absolute = false;
  for (const auto& p : track.poses()) {
    if (!p.geodetic) continue;
    if (!first_geo) first_geo = &p;
    any_absolute = any_absolute || p.geodetic->alt_ref == AltitudeRef::Absolute;
  }
  std::optional<double> ground;
  if (home && home->ground_abs_alt_m) {
    ground = home->ground_abs_alt_m;
  } else if (any_absolute && first_geo && first_geo->geodetic->alt_ref == AltitudeRef::Absolute) {
    ground = first_geo->geodetic->alt_m - first_pose_height_agl_m;
    log::warn("{}: altitudes are above sea level and no ground altitude was given (--home LAT,LON,GROUND_ALT): "
              "the first position is taken as {} m above the ground (ground at {:.2f} m)",
              track.source(), first_pose_height_agl_m, *ground);
  }
  if (home) return GeoFrame(home->lat_deg, home->lon_deg, ground);
  if (track.home) return GeoFrame(track.home->lat_deg, track.home->lon_deg, ground);
  if (first_geo) return GeoFrame(first_geo->geodetic->lat_deg, first_geo->geodetic->lon_deg, ground);
  return std::nullopt;  // purely ENU telemetry: W has no geodetic anchor
}

std::string groundReference(const TelemetryTrack& track, const std::optional<HomePoint>& home) {
  const bool any_absolute = std::any_of(track.poses().begin(), track.poses().end(), [](const FramePose& p) {
    return p.geodetic && p.geodetic->alt_ref == AltitudeRef::Absolute;
  });
  if (!any_absolute) return track.isFixed() ? "--pose altitude above the ground" : "take-off (relative altitudes)";
  if (home && home->ground_abs_alt_m) return "--home ground altitude";
  return "first block taken as on the ground";
}

Transform cameraPoseOf(const FramePose& pose) {
  if (!pose.p_W)
    throw std::logic_error("pose of frame " + (pose.frame.empty() ? std::to_string(pose.index) : pose.frame) +
                                " has no ENU position (resolve the telemetry first)");
  return cameraPose(*pose.p_W, pose.heading_deg, pose.pitch_deg, pose.roll_deg);
}

std::vector<double> parseNumberList(std::string_view text, std::string_view what, std::size_t lo, std::size_t hi,
                                    std::string_view form) {
  std::vector<double> v;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string_view part = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    auto x = detail::parseDouble(part);
    if (!x)
      throw InputError("\"" + std::string(detail::trim(part)) + "\" is not a number (expected " + std::string(form) + ")",
                       {std::string(what), 0, ""});
    if (!(std::abs(*x) <= 1e6))
      throw InputError("\"" + std::string(detail::trim(part)) + "\" is out of range (|value| <= 1e6)", {std::string(what), 0, ""});
    v.push_back(*x);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (v.size() < lo || v.size() > hi)
    throw InputError("expected " + std::string(form) + ", got " + std::to_string(v.size()) + " numbers", {std::string(what), 0, ""});
  return v;
}

FixedPose parseFixedPose(std::string_view text, std::string_view what) {
  const auto v = parseNumberList(text, what, 1, 4, "ALT[,PITCH[,HEADING[,ROLL]]]");
  FixedPose f;
  f.altitude_m = v[0];
  if (v.size() > 1) f.pitch_deg = v[1];
  if (v.size() > 2) f.heading_deg = v[2];
  if (v.size() > 3) f.roll_deg = v[3];
  if (std::abs(f.heading_deg) > 360.0) throw InputError("heading must be in [-360, 360] degrees", {std::string(what), 0, ""});
  try {
    (void)TelemetryTrack::fixed(f);  // validates
  } catch (const InputError& e) {
    throw InputError(e.what(), {std::string(what), 0, ""});
  }
  return f;
}

HomePoint parseHomePoint(std::string_view text, std::string_view what) {
  const auto v = parseNumberList(text, what, 2, 3, "LAT,LON[,ALT]");
  if (std::abs(v[0]) > 90.0 || std::abs(v[1]) > 180.0)
    throw InputError("latitude/longitude out of range", {std::string(what), 0, ""});
  HomePoint h;
  h.lat_deg = v[0];
  h.lon_deg = v[1];
  if (v.size() > 2) h.ground_abs_alt_m = v[2];
  return h;
}

Geodetic parseGeodetic(std::string_view text, std::string_view what) {
  const auto v = parseNumberList(text, what, 3, 3, "LAT,LON,ALT");
  if (std::abs(v[0]) > 90.0 || std::abs(v[1]) > 180.0)
    throw InputError("latitude must be in [-90, 90] and longitude in [-180, 180]", {std::string(what), 0, ""});
  return {v[0], v[1], v[2], AltitudeRef::RelativeToHome};
}

Vec3 parseEnu(std::string_view text, std::string_view what) {
  const auto v = parseNumberList(text, what, 3, 3, "E,N,U");
  return {v[0], v[1], v[2]};
}

}  // namespace gapf::mapping
