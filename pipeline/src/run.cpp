#include "gapf/common/input_error.hpp"
#include "gapf/common/quote.hpp"
#include "gapf/pipeline/run.hpp"
#include "gapf/pipeline/run_steps.hpp"
#include "gapf/pipeline/run_params.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/detect/params.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/json_adapter.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/photo_metadata.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/keyframes.hpp"
#include "gapf/pipeline/read_ahead.hpp"
#include "gapf/pipeline/track.hpp"
#include "text_format.hpp"
#include "frame_source.hpp"
#include "image_read.hpp"
#include "path_document.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"
#include "gapf/world/primitive_world.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>

namespace gapf::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {


bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool isSrt(const fs::path& p) { return text::lower(p.extension().string()) == ".srt"; }

bool hasImages(const fs::path& dir) {
  if (!isDir(dir)) return false;
  for (const auto& e : fs::directory_iterator(dir))
    if (isFile(e.path()) && isImage(e.path())) return true;
  return false;
}

// The videos in `dir`, sorted by name.
std::vector<fs::path> videosIn(const fs::path& dir) {
  std::vector<fs::path> videos;
  for (const auto& e : sortedEntries(dir))
    if (isFile(e) && isVideo(e)) videos.push_back(e);
  return videos;
}

// Telemetry and camera files beside a sequence's frames. An image folder's .srt whose stem is one
// of `videos` (the folder's) is that video's: in a camera's folder (`card`: photos with their own
// GPS beside videos, as DJI writes DCIM/100MEDIA) the images do not take it; otherwise they are
// frames taken from that video and do.
void findSidecars(const fs::path& dir, const std::string& video_stem, SequenceInput& s, const std::vector<fs::path>& videos = {},
                  bool card = false) {
  std::vector<fs::path> candidates;
  if (!video_stem.empty()) candidates = {dir / (video_stem + ".srt"), dir / (video_stem + ".SRT")};
  else candidates = {dir / "poses.jsonl", dir / "poses.csv"};
  for (const auto& c : candidates)
    if (isFile(c)) {
      s.telemetry = c;
      break;
    }
  if (s.telemetry.empty() && video_stem.empty()) {
    std::set<std::string> stems;  // lower case: DJI_0003.MP4 owns DJI_0003.SRT
    for (const auto& v : videos) stems.insert(text::lower(v.stem().string()));
    for (const auto& e : sortedEntries(dir)) {
      if (!isFile(e) || !isSrt(e)) continue;
      const bool claimed = stems.count(text::lower(e.stem().string())) > 0;
      if (card && claimed) continue;
      s.telemetry = e;
      s.telemetry_is_orphan_srt = !claimed;
      break;
    }
  }
  if (isFile(dir / "camera.json")) s.camera = dir / "camera.json";
}

SequenceInput videoSequence(const fs::path& path) {
  SequenceInput s;
  s.name = path.stem().string();
  s.video = path;
  findSidecars(path.parent_path(), path.stem().string(), s);
  return s;
}

// Photos to look at for "a camera's folder": its first photos carry GPS (a card's first photo
// may be shot before the fix, rarely eight).
constexpr std::size_t kCardProbePhotos = 8;

// The sequences `path` is on its own: a video; or a folder of images (or with a frames/ folder).
// A camera's folder, photos with their own GPS beside videos (a DJI card's DCIM/100MEDIA), is one
// sequence of its photos plus one per video. Images without GPS beside a video are frames taken
// from it (with its SRT): one sequence, as before, and the video is not run again.
std::vector<SequenceInput> sequencesIn(const fs::path& path) {
  if (isFile(path) && isVideo(path)) return {videoSequence(path)};
  if (!isDir(path)) return {};
  SequenceInput s;
  if (hasImages(path / "frames")) s.frames_dir = path / "frames";
  else if (hasImages(path)) s.frames_dir = path;
  else return {};
  s.name = fs::absolute(path).lexically_normal().filename().string();
  if (s.name.empty()) s.name = fs::absolute(path).lexically_normal().parent_path().filename().string();
  const std::vector<fs::path> videos = videosIn(path);
  const bool card = s.frames_dir == path && !videos.empty() && mapping::folderHasPhotoGps(path, kCardProbePhotos);
  findSidecars(path, "", s, videos, card);
  std::vector<SequenceInput> out{s};
  if (card)
    for (const auto& v : videos) out.push_back(videoSequence(v));
  return out;
}

}  // namespace

std::vector<SequenceInput> discoverSequences(const fs::path& input) {
  std::error_code ec;
  if (!fs::exists(input, ec))
    throw InputError(quoteUserBytes(input.string(), 200) + (ec ? ": " + ec.message() : std::string(": no such file or folder")));
  if (auto own = sequencesIn(input); !own.empty()) return own;
  if (!isDir(input))
    throw InputError(input.string() + ": not a folder of images, a folder of sequences or a video file");
  std::vector<SequenceInput> out;
  for (const auto& e : sortedEntries(input))
    for (auto& s : sequencesIn(e)) out.push_back(std::move(s));
  if (out.empty())
    throw InputError(input.string() + ": no images, frames/ folders or videos found (images: .jpg .png .bmp .tif; videos: .mp4 .mov .avi .mkv)");
  return out;
}

bool sequenceComplete(const fs::path& out_dir) {
  const fs::path path_json = out_dir / "path.json";
  if (!fs::is_regular_file(path_json) || !fs::is_regular_file(out_dir / "obstacles.json") ||
      !fs::is_regular_file(out_dir / "map.bt"))
    return false;
  try {
    const json doc = json::parse(readFile(path_json));
    // Only a fully successful sequence is complete: a partial path, a timeout or a coverage
    // failure is redone on the next run (README "Resume").
    return doc.value("format", "") == planning::kPathFormat && doc.value("status", "") == "exact";
  } catch (const std::exception&) {
    return false;
  }
}

// Progress on stderr: a redrawn line on a terminal, nothing otherwise (the batch logs a line per
// sequence instead).
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO)) {}
  void sequence(int i, int n, const std::string& name) {
    prefix_ = "[" + std::to_string(i) + "/" + std::to_string(n) + "] " + name;
  }
  // Frames read (decoded or grabbed past), frames detected of those planned, time left.
  void keyframes(int read, int total, int detected, int planned, double eta_s) {
    if (!enabled_) return;
    std::fprintf(stderr, "\r%s frames read %d/%d, detected %d/%d, %s left   ", prefix_.c_str(), read, total, detected,
                 std::max(planned, detected), eta_s >= 0 ? (std::to_string(static_cast<int>(eta_s + 0.5)) + " s").c_str() : "?");
    std::fflush(stderr);
  }
  void stage(const char* what) {
    if (!enabled_) return;
    std::fprintf(stderr, "\r%s %-50s", prefix_.c_str(), what);
    std::fflush(stderr);
  }
  void done() {
    if (!enabled_) return;
    std::fprintf(stderr, "\r%*s\r", 100, "");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::string prefix_;
};

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The camera a photo's metadata gives (EXIF/XMP), for frames whose pose is not the photos' own;
// none for an image without it. A photo whose metadata exiv2 cannot read gives none either: the
// frame then needs --camera or --hfov like any image, and the error says so.
std::optional<mapping::PhotoCamera> cameraOfPhoto(const fs::path& file) {
  try {
    return mapping::photoCamera(mapping::readPhotoMetadata(file));
  } catch (const InputError&) {
    return std::nullopt;
  }
}

CameraIntrinsics loadCamera(const SequenceInput& in, const RunConfig& cfg, const cv::Size& frame_size) {
  const fs::path file = !cfg.camera.empty() ? cfg.camera : in.camera;
  CameraIntrinsics k;
  if (!file.empty()) {
    k = mapping::loadCameraFile(file);
  } else if (cfg.hfov_deg) {
    k = CameraIntrinsics::fromHorizontalFov(frame_size.width, frame_size.height, *cfg.hfov_deg);
  } else {
    throw InputError("sequence '" + in.name + "': no camera intrinsics (camera.json beside the frames); give --camera FILE or --hfov DEG");
  }
  if (k.width != frame_size.width || k.height != frame_size.height)
    throw InputError("sequence '" + in.name + "': the camera file is for " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                    " frames but the frames are " + std::to_string(frame_size.width) + "x" + std::to_string(frame_size.height));
  return k;
}

}  // namespace

// Step detectAndLift (run_steps.hpp): here beside the frame reader and the progress line.
FrameStage detectAndLift(const SequenceInput& in, const detect::Detector& detector, const RunConfig& cfg,
                         const SequencePoses& poses, SequenceReport& report, Progress* progress) {
  FrameSource frames(in);
  report.frames_total = frames.total();
  const double fps = cfg.video_fps > 0 ? cfg.video_fps : frames.fps();
  const mapping::TelemetryTrack& track = poses.track;
  const fs::path& telemetry_source = poses.source;
  const bool by_name = !frames.isVideo() && std::any_of(track.poses().begin(), track.poses().end(), [](const auto& p) { return !p.frame.empty(); });
  const bool srt = isSrt(telemetry_source);

  FrameStage out(cfg.lift.ground_z, cfg.lift.max_range_m, cfg.coverage);
  out.coverage.setTerrain(poses.terrain);
  json& skipped = out.skipped;
  // Photos the photo track left out, with why (no GPS, a thermal image): their frames say so.
  const std::map<std::string, std::string> left_out(track.info.files_skipped.begin(), track.info.files_skipped.end());
  auto skip = [&](const std::string& frame, const std::string& why) {
    ++report.frames_skipped;
    skipped.push_back({{"frame", frame}, {"reason", why}});
    log::warn("{}: frame {} skipped: {}", in.name, frame, why);
  };

  std::optional<mapping::ObstacleMapper>& mapper = out.mapper;
  std::optional<CameraIntrinsics>& camera = out.camera;
  std::vector<Vec3>& camera_positions = out.camera_positions;
  std::vector<TrackRow>& track_rows = out.track_rows;  // track.csv / track.geojson
  GroundCoverage& coverage = out.coverage;
  mapping::FusionConfig fusion = cfg.fusion;
  fusion.threat = cfg.threat;
  auto poseOf = [&](int i) -> std::optional<mapping::FramePose> {
    if (cfg.fixed_pose) return track.poses().front();
    if (frames.isVideo()) return fps > 0 ? track.forVideoFrame(i, fps) : track.findIndex(i + 1);
    if (by_name) return track.findFrame(frames.name(i));
    return track.findIndex(srt ? i + 1 : i);  // SRT blocks count from 1, pose-file indices from 0
  };
  // Keyframes are chosen from the telemetry before decoding (keyframes.hpp); --frame-step K is step:K.
  KeyframeConfig key_cfg = cfg.keyframes;
  if (cfg.frame_step > 1) {
    key_cfg.rule = KeyframeConfig::Rule::Step;
    key_cfg.step = cfg.frame_step;
  }
  key_cfg.ground_z = cfg.lift.ground_z;
  const bool camera_given = !cfg.camera.empty() || !in.camera.empty() || cfg.hfov_deg.has_value();
  KeyframeSelector keys(key_cfg, !cfg.fixed_pose);
  keys.setTerrain(poses.terrain);
  KeyframeEta eta;
  // Is frame i decoded (a keyframe, or a frame without a pose, skipped with the reason) or passed
  // over, in keyframe state k?
  auto decodes = [&](int i, const std::optional<mapping::FramePose>& pose, const KeyframeSelector& k) {
    return k.candidate(i) && !(pose && pose->p_W && !k.wants(*pose));
  };
  // The next frames are read on a thread while this one is detected (read_ahead.hpp). Only
  // auto's decisions depend on which frames were used (keyframes.hpp: every other rule, and auto
  // without motion, takes frames by index).
  const bool by_outcome = key_cfg.rule == KeyframeConfig::Rule::Auto && !cfg.fixed_pose;
  ReadAhead<cv::Mat, KeyframeSelector> ahead(
      frames, static_cast<std::size_t>(cfg.read_ahead), [&](int i, const KeyframeSelector& k) { return decodes(i, poseOf(i), k); },
      keys, by_outcome);
  for (int i = 0;; ++i) {
    throwIfInterrupted();
    auto t0 = Clock::now();
    const auto t_frame = t0;
    if (!frames.has(i)) break;
    const std::optional<mapping::FramePose> pose = poseOf(i);
    if (!decodes(i, pose, keys)) {
      if (!ahead.take(i, false, keys).more) break;
      const double passed_s = since(t0);
      report.detect_s += passed_s;  // reading is part of the detect stage, as for keyframes
      eta.skipped(passed_s);
      if (progress && i % 30 == 0) progress->keyframes(i + 1, report.frames_total, report.frames_used, eta.planned, eta.left(i + 1, report.frames_total));
      continue;
    }
    auto frame = ahead.take(i, true, keys);
    if (!frame.more) break;
    const cv::Mat& bgr = frame.pixels;
    const std::string name = frames.name(i);
    if (bgr.empty()) {
      report.detect_s += since(t0);
      skip(name, frame.why);
      continue;
    }
    if (!pose || !pose->p_W) {
      report.detect_s += since(t0);
      const auto why = left_out.find(name);
      skip(name, why != left_out.end() ? why->second
                                       : "no telemetry for this frame in " +
                                             (telemetry_source.empty() ? std::string("the fixed pose") : telemetry_source.string()));
      continue;
    }
    // The camera: --camera, camera.json or --hfov for every frame; else each photo's own metadata
    // (photo_metadata.hpp), scaled to the decoded size, so photos of several cameras keep theirs.
    // The photo's camera holds when its pose comes from elsewhere too (a PPK pose file, --pose).
    CameraIntrinsics k_frame;
    std::string k_source;
    std::optional<mapping::PhotoCamera> own_camera;
    if (!camera_given) {
      if (pose->camera) own_camera = mapping::PhotoCamera{*pose->camera, pose->camera_source};
      else if (!frames.isVideo()) own_camera = cameraOfPhoto(in.frames_dir / name);
    }
    if (own_camera) {
      try {
        k_frame = mapping::scaledCamera(own_camera->k, bgr.cols, bgr.rows, name);
      } catch (const InputError& e) {
        report.detect_s += since(t0);
        skip(name, e.what());
        continue;
      }
      k_source = own_camera->source;
      if (!camera) {
        camera = k_frame;
        mapper.emplace(k_frame, cfg.lift, fusion, poses.terrain);
      }
    } else {
      if (!camera) {
        camera = loadCamera(in, cfg, bgr.size());
        mapper.emplace(*camera, cfg.lift, fusion, poses.terrain);
      } else if (bgr.cols != camera->width || bgr.rows != camera->height) {
        report.detect_s += since(t0);
        skip(name, "frame size differs from the camera's");
        continue;
      }
      k_frame = *camera;
      k_source = !cfg.camera.empty() ? "--camera " + cfg.camera.string() : !in.camera.empty() ? in.camera.string() : "--hfov";
    }
    if (std::none_of(out.cameras.begin(), out.cameras.end(), [&](const auto& c) { return c.second == k_source && c.first.fx == k_frame.fx; }))
      out.cameras.emplace_back(k_frame, k_source);
    if (ahead.wantsAssumptions()) {  // the reader plans the next frames as if this one is used
      KeyframeSelector if_used = keys;
      if_used.setCamera(k_frame);
      if_used.accept(i, *pose);
      ahead.assume(i, if_used);
    }
    std::vector<detect::Detection> detections;
    if (std::string why = frameFailure([&] { detections = detector.detect(bgr); }); !why.empty()) {
      report.detect_s += since(t0);
      skip(name, "detection failed: " + why);
      continue;
    }
    report.detect_s += since(t0);

    t0 = Clock::now();
    std::vector<mapping::Detection2D> kept;
    for (const auto& d : detections) {
      if (d.discarded()) continue;
      kept.push_back({d.box.x1, d.box.y1, d.box.x2, d.box.y2, *d.obstacle_class, d.score});
    }
    report.detections += static_cast<int>(kept.size());
    const Transform T_W_C = mapping::cameraPoseOf(*pose);
    camera_positions.push_back(T_W_C.translation());
    track_rows.push_back({i, name, *pose});
    coverage.addFrame(k_frame, T_W_C);
    mapper->addFrame(i, k_frame, T_W_C, kept);
    ++report.frames_used;
    report.mapping_s += since(t0);
    keys.setCamera(k_frame);
    keys.accept(i, *pose);
    eta.detected(since(t_frame));
    if (progress && eta.planned < 0 && report.frames_total > 0)
      eta.planned = report.frames_used + plannedKeyframes(keys, i + 1, report.frames_total, poseOf);
    if (progress) progress->keyframes(i + 1, report.frames_total, report.frames_used, eta.planned, eta.left(i + 1, report.frames_total));
  }
  if (report.frames_used == 0)
    throw InputError("sequence '" + in.name + "': no usable frame (" + std::to_string(report.frames_skipped) + " skipped" +
                    (skipped.empty() ? std::string() : ", first: " + skipped.front()["reason"].get<std::string>()) + ")");
  out.keyframes = keys.toJson();
  return out;
}

// One sequence, as the named steps of run_steps.hpp.
SequenceReport processSequence(const SequenceInput& in, const detect::Detector& detector, const RunConfig& cfg,
                               const fs::path& out_dir, Progress* progress) {
  SequenceReport report;
  report.name = in.name;
  removeStaleTemporaries(out_dir);
  const SequencePoses poses = loadSequencePoses(in, cfg);
  checkSequenceInputs(in, cfg, poses);
  const FrameStage frames = detectAndLift(in, detector, cfg, poses, report, progress);

  auto t0 = Clock::now();
  if (progress) progress->stage("mapping");
  const SequenceMap map = buildSequenceMap(in, cfg, poses, frames);
  report.obstacles = static_cast<int>(map.obstacles.size());
  writeMapFiles(in, cfg, map, out_dir);
  report.mapping_s += since(t0);

  t0 = Clock::now();
  if (progress) progress->stage("planning");
  const SequencePlan plan = planSequence(cfg, map, in.name);
  report.planning_s = since(t0);
  throwIfInterrupted();  // a plan cut short by a signal is not a result

  const json doc = sequenceDocument(in, detector.info(), cfg, poses, frames, map, plan, report);
  writeSequenceOutputs(doc, cfg, frames, poses, out_dir);
  if (progress) progress->done();
  return report;
}

std::vector<SequenceReport> runBatch(const fs::path& input, const fs::path& out, const RunConfig& cfg,
                                     const BatchOptions& batch, int& failures) {
  // A library caller's RunConfig meets the same declared ranges as the command line's.
  checkParams(cfg, "gapf run");
  checkParams(cfg.detector, "detector");
  planning::makePlanner(cfg.planner, cfg.planners);
  if (batch.shard_count < 1 || batch.shard_index < 0 || batch.shard_index >= batch.shard_count)
    throw InputError("--shard must be k/n with 1 <= k <= n");
  const std::vector<SequenceInput> all = discoverSequences(input);
  std::vector<SequenceInput> mine;
  for (size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(batch.shard_count)) == batch.shard_index) mine.push_back(all[i]);
  std::set<std::string> names;
  for (const auto& s : all)
    if (!names.insert(s.name).second) throw InputError(input.string() + ": two sequences are both named '" + s.name + "'");

  // Load the model once, before any output: a bad model fails the whole run.
  detect::ClassMap class_map = cfg.class_map.empty() ? detect::ClassMap{} : detect::loadClassMap(cfg.class_map);
  const detect::Detector detector(cfg.model, class_map, cfg.detector);

  Progress progress(!batch.quiet);
  std::vector<SequenceReport> reports;
  failures = 0;
  const InterruptGuard interrupt_guard;  // SIGINT/SIGTERM: abandon the current sequence, stop
  for (size_t i = 0; i < mine.size(); ++i) {
    const SequenceInput& s = mine[i];
    const fs::path dir = out / s.name;
    progress.sequence(static_cast<int>(i + 1), static_cast<int>(mine.size()), s.name);
    if (!batch.force && sequenceComplete(dir)) {
      SequenceReport r;
      r.name = s.name;
      r.resumed = true;
      reports.push_back(r);
      if (!batch.quiet) log::info("[{}/{}] {}: complete, skipped (use --force to rerun)", i + 1, mine.size(), s.name);
      continue;
    }
    try {
      throwIfInterrupted();
      SequenceReport r = processSequenceAtomically(s, detector, cfg, dir, &progress);
      if (!r.success()) ++failures;
      if (!batch.quiet)
        log::info("[{}/{}] {}: {} — {} frames used, {} skipped, {} obstacles -> {}", i + 1, mine.size(), s.name, r.status,
                  r.frames_used, r.frames_skipped, r.obstacles, (dir / "path.json").string());
      reports.push_back(r);
    } catch (const Interrupted& e) {
      progress.done();
      log::error("[{}/{}] {}: {}: stopped here, this sequence abandoned (no output of it written); {} of {} sequences "
                 "before it done; rerun the same command to resume", i + 1, mine.size(), s.name, e.what(), i, mine.size());
      throw;
    } catch (const OutputError& e) {  // a full disk fails every sequence after it too
      progress.done();
      log::error("[{}/{}] {}: {}", i + 1, mine.size(), s.name, e.what());
      throw;
    } catch (const std::exception& e) {
      progress.done();
      ++failures;
      log::error("[{}/{}] {}: {}", i + 1, mine.size(), s.name, e.what());
      SequenceReport r;
      r.name = s.name;
      r.status = std::string("error: ") + e.what();
      reports.push_back(r);
      if (mine.size() == 1) throw;  // a single sequence: its error is the run's (main() maps it)
    }
  }
  return reports;
}

}  // namespace gapf::pipeline
