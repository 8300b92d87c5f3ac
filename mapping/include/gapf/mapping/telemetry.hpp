#pragma once
// Camera pose per frame: a time series of FramePose from a pose file, DJI SRT subtitles, or one
// fixed pose; then resolved into W (ENU) and turned into T_W_C with gapf::cameraPose (the angle
// convention of gapf/common/camera.hpp: heading clockwise from north, pitch -90 = nadir).
#include "gapf/common/camera.hpp"
#include "gapf/mapping/geo.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace gapf::mapping {

// Where a camera angle came from (path.json "telemetry.angle_sources", track.csv).
enum class AngleSource {
  File,      // a pose file's heading_deg / pitch_deg / roll_deg
  Gimbal,    // SRT gb_yaw / gb_pitch / gb_roll or G.PRY
  Aircraft,  // SRT F.PRY yaw (the aircraft's heading; the gimbal is assumed to face forward)
  Given,     // the user's --pose
  Track,     // the direction of flight (TelemetryTrack::resolve)
  Default,   // AttitudeDefaults
  // Photos' own metadata (photo_metadata.hpp), in this order of precedence:
  PhotoGimbal,      // XMP drone-dji:GimbalYaw/Pitch/RollDegree
  PhotoMakerNotes,  // DJI MakerNotes CameraYaw/Pitch/Roll (older models without XMP)
  PhotoFlight,      // the flight attitude (XMP Flight*Degree or MakerNotes Yaw/Pitch/Roll), gimbal assumed level
};
const char* toString(AngleSource s);

struct FramePose {
  std::string frame;  // image file name (pose files); empty for SRT entries
  int index = -1;     // frame / subtitle index (SRT block number, pose file "index")
  double t = 0.0;     // seconds from the start of the recording
  std::optional<Vec3> p_W;          // ENU position of the camera
  std::optional<Geodetic> geodetic;  // WGS84 position (resolved into p_W by TelemetryTrack::resolve)
  double heading_deg = 0.0;
  double pitch_deg = -90.0;
  double roll_deg = 0.0;
  // False when the value is a configured default (or, for heading, derived from the track).
  bool heading_from_telemetry = false;
  bool pitch_from_telemetry = false;
  AngleSource heading_source = AngleSource::Default;
  AngleSource pitch_source = AngleSource::Default;
  AngleSource roll_source = AngleSource::Default;
  // True for a pose interpolated between the good neighbours of skipped SRT blocks.
  bool interpolated = false;
  int source_line = 0;  // line of the file it came from (for messages)
  // The camera a photo's own metadata gives (photo_metadata.hpp), in its pixel size.
  std::optional<CameraIntrinsics> camera;
  std::string camera_source;
};

// Used where telemetry lacks the camera attitude.
struct AttitudeDefaults {
  double heading_deg = 0.0;  // north
  double pitch_deg = -90.0;  // nadir: the usual survey/mapping gimbal setting
  double roll_deg = 0.0;
  // True when the user gave these angles (--pose beside telemetry): their source is Given and
  // the heading is not derived from the direction of flight.
  bool given = false;
};

// One fixed pose for image folders without telemetry (command line: altitude, pitch, heading).
struct FixedPose {
  double altitude_m = 30.0;  // above the ground at W's origin
  double pitch_deg = -90.0;
  double heading_deg = 0.0;
  double roll_deg = 0.0;
};

struct ResolveConfig {
  // Where the telemetry has no heading: take the direction of flight (course over ground from the
  // ENU track), falling back to default_heading_deg while hovering (MappingConfig copies its
  // AttitudeDefaults::heading_deg here; a default-constructed ResolveConfig keeps north).
  bool heading_from_track = true;
  double track_min_displacement_m = 1.0;  // course needs at least this horizontal displacement
  double default_heading_deg = 0.0;
};

// The command line's values, parsed here alone (gapf run, telemetry and export use these). All
// throw gapf::InputError naming `what` (the option or field).
// lo..hi comma-separated finite numbers, each |v| <= 1e6 (beyond 1000 km is a typing error);
// `form` names the expected form in the message.
std::vector<double> parseNumberList(std::string_view text, std::string_view what, std::size_t lo, std::size_t hi,
                                    std::string_view form);
// "ALT[,PITCH[,HEADING[,ROLL]]]" (metres, degrees; the rest from FixedPose's defaults): altitude
// > 0, pitch in [-90, 90], heading in [-360, 360].
FixedPose parseFixedPose(std::string_view text, std::string_view what = "--pose");
// "LAT,LON[,ALT]" (degrees; ALT = the absolute altitude of the ground at home).
HomePoint parseHomePoint(std::string_view text, std::string_view what = "--home");
// "LAT,LON,ALT" (degrees, metres relative to home).
Geodetic parseGeodetic(std::string_view text, std::string_view what);
// "E,N,U" (metres in W).
Vec3 parseEnu(std::string_view text, std::string_view what);

// An SRT block the reader could not use (N/A or 0,0 position, no altitude, cut off).
struct SkippedBlock {
  int number = 0;               // the block's number
  int line = 0;                 // its first line
  std::optional<double> t;      // its time, when readable
  std::string reason;
};

// What the reader found, for path.json and `gapf telemetry`.
struct TelemetryInfo {
  std::string format;          // "pose file" | "DJI SRT"
  std::string dialect;         // SRT: the dialect of the first usable block (mapping/README.md table)
  std::string time_source;     // "timecode" | "date line" | "DiffTime" | "t" | "none"
  std::string altitude_field;  // "rel_alt" | "H" | "BAROMETER" | "Hb" | "altitude" | "abs_alt" | "GPS" | "--altitude" | "enu" | "alt"
  AltitudeRef altitude_ref = AltitudeRef::RelativeToHome;
  int blocks_total = 0;        // SRT blocks (pose file: records)
  std::vector<SkippedBlock> skipped;
  // Photos (photo_metadata.hpp): where each photo's pose came from, and the files left out.
  struct PhotoSources {
    std::string file, time, position, altitude, attitude, camera, model;
    std::optional<double> takeoff_ground_abs_m;  // AbsoluteAltitude - RelativeAltitude
  };
  std::vector<PhotoSources> photos;
  std::vector<std::pair<std::string, std::string>> files_skipped;  // file, reason
};

class TelemetryTrack {
 public:
  TelemetryTrack() = default;
  // `poses` in file order; they must have strictly increasing t when `has_time`.
  TelemetryTrack(std::string source, std::vector<FramePose> poses, bool has_time);
  static TelemetryTrack fixed(const FixedPose& pose);

  const std::string& source() const { return source_; }
  const std::vector<FramePose>& poses() const { return poses_; }
  bool hasTime() const { return has_time_; }
  bool isFixed() const { return fixed_; }
  bool empty() const { return poses_.empty(); }

  // A home point recorded by the telemetry itself (DJI HOME(lon, lat)).
  std::optional<Geodetic> home;
  TelemetryInfo info;

  // By image file name (compared by file name, without directories).
  std::optional<FramePose> findFrame(std::string_view name) const;
  // By index (pose file "index" or SRT block number). A skipped SRT block between two good ones
  // gets the pose interpolated between them (in time when both have times, else by number),
  // marked `interpolated`.
  std::optional<FramePose> findIndex(int index) const;
  // Interpolated linearly between the neighbouring entries (heading along the shorter arc);
  // std::nullopt before the first entry or after the last by more than `tolerance_s`.
  std::optional<FramePose> atTime(double t, double tolerance_s = 0.5) const;
  // Frame i of a video at `fps`: atTime(i / fps).
  std::optional<FramePose> forVideoFrame(int i, double fps, double tolerance_s = 0.5) const;

  // Throwing variants: the message names the telemetry file and the frame.
  FramePose frame(std::string_view name) const;
  FramePose videoFrame(int i, double fps) const;

  // Fills p_W of every pose from its geodetic position (`geo` may be empty for purely ENU
  // telemetry) and, if configured, the heading of poses without one from the direction of flight.
  // Throws gapf::InputError (naming the source and line) for a pose it cannot place.
  void resolve(const std::optional<GeoFrame>& geo, const ResolveConfig& cfg = {});

 private:
  std::string source_;
  std::vector<FramePose> poses_;
  bool has_time_ = false;
  bool fixed_ = false;
  // Lookups by frame file name and by index, built once in the constructor (names and indices
  // never change after it): the first pose with that key, as a linear search in file order found.
  std::unordered_map<std::string, std::size_t> by_frame_;
  std::unordered_map<int, std::size_t> by_index_;
};

// The origin of W for a track: the given home point; else the telemetry's own HOME; else the
// first pose; std::nullopt when there is none (ENU-only telemetry, no home point). Its ground's
// absolute altitude: the home point's, else (only needed when the track has absolute altitudes)
// the first pose's absolute altitude minus `first_pose_height_agl_m` (0: it starts on the ground).
std::optional<GeoFrame> geoFrameFor(const TelemetryTrack& track, const std::optional<HomePoint>& home = std::nullopt,
                     double first_pose_height_agl_m = 0.0);

// Which ground W's heights are measured from, for path.json ("telemetry.altitude_reference"):
// "take-off (relative altitudes)", "--home ground altitude", or, for above-sea-level altitudes
// without it, "first block taken as on the ground" (geoFrameFor warns then).
std::string groundReference(const TelemetryTrack& track, const std::optional<HomePoint>& home);

// T_W_C of a resolved pose (throws std::logic_error if p_W is missing: resolve() first).
Transform cameraPoseOf(const FramePose& pose);

// ---- pose files -------------------------------------------------------------------------------
// JSON lines (.jsonl/.json, or content starting with '{'), one object per line:
//   {"frame": "000001.png", "t": 0.0, "enu": [x, y, z], "heading_deg": 90, "pitch_deg": -45,
//    "roll_deg": 0}
// "index" (integer) may replace "frame"; "lat", "lon" with "rel_alt" (metres above home) or "alt"
// (= "abs_alt": absolute height, as GPS and tools/scene write it) may replace "enu"; "enu" wins
// when both are given, then "rel_alt". "t" optional (then the track has no time). Missing attitude -> defaults.
// CSV: a header line naming the columns (frame|index, t, x, y, z | lat, lon, rel_alt|alt|abs_alt,
// heading_deg, pitch_deg, roll_deg), then one row per frame; empty cells are missing values.
// Every error names the file and the line.
TelemetryTrack loadPoseFile(const std::filesystem::path& path, const AttitudeDefaults& defaults = {});
TelemetryTrack parsePoseFile(std::string_view text, std::string_view source, bool csv,
                             const AttitudeDefaults& defaults = {});

// ---- DJI SRT ----------------------------------------------------------------------------------
// One tolerant reader for every dialect (mapping/README.md "Telemetry": the dialect table, the
// altitude references). Blocks without a usable position (N/A, n/a, 0,0), without an altitude
// while others have one, or cut off at the end of the file are skipped with one warning and
// listed in TelemetryTrack::info.skipped; frames on them are interpolated (findIndex, atTime).
// Every error is gapf::InputError starting "file:line: ".
struct SrtConfig {
  AttitudeDefaults defaults;
  // An incomplete last block (file cut off) is skipped like any bad block; false: it is an error.
  bool allow_truncated_last_block = true;
  // Blocks at N/A or 0.0, 0.0 (no GPS fix yet) are skipped; false: they are errors.
  bool skip_no_fix = true;
  // A block with a broken field (not a number, out of range, a malformed time line) is skipped
  // and listed with the error as its reason; false: the error is fatal.
  bool skip_bad_blocks = true;
  // Height above the ground for every block (--altitude): replaces the file's altitudes and lets
  // a file without any altitude be used.
  std::optional<double> altitude_m;
};

TelemetryTrack loadSrt(const std::filesystem::path& path, const SrtConfig& cfg = {});
TelemetryTrack parseSrt(std::string_view text, std::string_view source, const SrtConfig& cfg = {});

}  // namespace gapf::mapping
