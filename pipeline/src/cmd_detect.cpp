// gapf detect: frames (image | folder of images | video) -> YOLOv8 detections, one JSON per frame.
#include "gapf/common/input_error.hpp"
#include "gapf/common/quote.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "speed_options.hpp"
#include "gapf/pipeline/commands.hpp"
#include "cli_checks.hpp"
#include "common_flags.hpp"
#include "frame_source.hpp"
#include "image_read.hpp"
#include "gapf/pipeline/prefetch.hpp"
#include "gapf/pipeline/resources.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>

namespace gapf::pipeline {
namespace {

namespace fs = std::filesystem;

struct DetectOptions {
  std::string model;
  std::string input;
  std::string class_map;
  std::string names;
  std::string out;
  std::string config;  // --config: its "detect" section
  bool annotate = false;
  bool quiet = false;  // --quiet: no summary line, no info logs
  // The detector's declared settings (detect/src/params.cpp): --keep-discarded, --conf, --iou,
  // --rect, applied over --config's.
  DeclaredOptions detector;
  int imgsz = 0;
  std::string tiles = "off";
  int threads = 0;
};

bool isImageFile(const fs::path& p) {
  static const std::set<std::string> ext{".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm"};
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext.count(e) > 0;
}

// BGR colours per obstacle class (discarded: gray).
cv::Scalar colourOf(const detect::Detection& d) {
  if (!d.obstacle_class) return {160, 160, 160};
  switch (*d.obstacle_class) {
    case ObstacleClass::Tree: return {60, 200, 60};
    case ObstacleClass::Pole: return {0, 200, 255};
    case ObstacleClass::Sign: return {255, 80, 200};
    case ObstacleClass::Building: return {255, 120, 0};
  }
  return {255, 255, 255};
}

cv::Mat annotate(const cv::Mat& bgr, const std::vector<detect::Detection>& dets) {
  cv::Mat img = bgr.clone();
  const int thick = std::max(1, img.cols / 640);
  for (const auto& d : dets) {
    const cv::Scalar col = colourOf(d);
    const cv::Point p1(cvRound(d.box.x1), cvRound(d.box.y1)), p2(cvRound(d.box.x2), cvRound(d.box.y2));
    cv::rectangle(img, p1, p2, col, thick);
    char label[128];
    std::snprintf(label, sizeof label, "%s %.2f", d.class_name.c_str(), d.score);
    int base = 0;
    const double scale = 0.4 * thick;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
    const cv::Point org(p1.x, std::max(ts.height + 2, p1.y - 2));
    cv::rectangle(img, org + cv::Point(0, base), org + cv::Point(ts.width, -ts.height - 2), col, cv::FILLED);
    cv::putText(img, label, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return img;
}

// Output that cannot be written throws OutputError: main() exits 2 for a path the user can fix,
// 4 for a full disk or an I/O error (README "Exit codes").
void writeOut(const fs::path& path, std::string_view contents) { writeFileAtomically(path, contents); }

struct Frame {
  cv::Mat bgr;
  detect::FrameRecord record;
  std::string stem;  // output file stem
};

class Runner {
 public:
  // Files go to `dir` (the staging folder of --out); messages name --out.
  Runner(const DetectOptions& opt, const detect::Detector& det, fs::path dir) : opt_(opt), det_(det), dir_(std::move(dir)) {}

  void process(const Frame& f) {
    std::vector<detect::Detection> dets;
    if (const std::string why = frameFailure([&] { dets = det_.detect(f.bgr); }); !why.empty())
      return skip(f.record.source, f.record.video_frame, "detection failed: " + why);
    detect::SummaryFrame s;
    s.frame = f.record;
    for (const auto& d : dets) (d.discarded() ? s.discarded : s.detections)++;
    if (opt_.out.empty()) {
      std::cout << detect::detectionsToJson(f.record, dets, det_.info(), det_.config(), -1) << std::flush;
    } else {
      // Output names stay unique even where a video frame's name meets an image's stem.
      std::string stem = f.stem;
      for (int k = 2; !stems_.insert(stem).second; ++k) stem = f.stem + "-" + std::to_string(k);
      s.json_file = stem + ".json";
      writeOut(dir_ / s.json_file,
                          detect::detectionsToJson(f.record, dets, det_.info(), det_.config()));
      if (opt_.annotate) {
        s.annotated_file = "annotated/" + stem + ".jpg";
        std::vector<unsigned char> buf;
        if (!cv::imencode(".jpg", annotate(f.bgr, dets), buf)) {
          throw std::runtime_error("cannot encode annotated image for " + f.record.source);
        }
        writeOut(dir_ / s.annotated_file,
                 std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
      }
    }
    std::map<std::string, int> by_class;
    for (const auto& d : dets) by_class[d.obstacle_class ? std::string(toString(*d.obstacle_class)) : "discarded"]++;
    std::string counts;
    for (const auto& [k, v] : by_class) counts += (counts.empty() ? "" : ", ") + k + " " + std::to_string(v);
    log::info("frame {} {}{}: {} detection(s){}", f.record.index, f.record.source,
              f.record.video_frame >= 0 ? "#" + std::to_string(f.record.video_frame) : std::string(), dets.size(),
              counts.empty() ? "" : " (" + counts + ")");
    frames_.push_back(std::move(s));
  }

  void skip(const std::string& source, int video_frame, const std::string& reason) {
    log::warn("skipping {}{}: {}", source, video_frame >= 0 ? "#" + std::to_string(video_frame) : std::string(), reason);
    skipped_.push_back({source, video_frame, reason});
  }

  int finish() {
    // A fatal outcome leaves no summary.json: its presence means the run finished.
    if (frames_.empty()) throw InputError("no frame of " + opt_.input + " could be read (" + std::to_string(skipped_.size()) + " skipped)");
    if (!opt_.out.empty()) {
      writeOut(dir_ / "summary.json",
               detect::summaryToJson(frames_, skipped_, det_.info(), det_.config(), opt_.class_map));
    }
    int total = 0;
    for (const auto& f : frames_) total += f.detections;
    if (!opt_.quiet)
      std::fprintf(stderr, "detect     %zu frame(s), %d detection(s), %zu skipped%s%s\n", frames_.size(), total,
                   skipped_.size(), opt_.out.empty() ? "" : ", written to ", opt_.out.c_str());
    if (frames_.empty()) throw InputError("no frame of " + opt_.input + " could be read");
    return skipped_.empty() ? 0 : 1;
  }

 private:
  const DetectOptions& opt_;
  const detect::Detector& det_;
  std::vector<detect::SummaryFrame> frames_;
  std::vector<detect::SkippedFrame> skipped_;
  std::set<std::string> stems_;
  fs::path dir_;
};

// --out is replaced as a whole (staged, then renamed into place): it must not hold the input,
// and an existing folder must be an earlier detect output (its summary.json) or empty, so that
// a mistyped --out never swaps away a folder of other files.
void checkDetectOut(const DetectOptions& opt) {
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(opt.out, ec);
  const fs::path in = fs::weakly_canonical(opt.input, ec);
  if (std::mismatch(out.begin(), out.end(), in.begin(), in.end()).first == out.end())
    throw InputError("--out " + quoteUserBytes(opt.out, 200) + " holds the input " + quoteUserBytes(opt.input, 200) +
                     ": the output folder is replaced as a whole; give another folder");
  if (fs::is_directory(opt.out, ec) && !fs::is_empty(opt.out, ec) && !fs::exists(fs::path(opt.out) / "summary.json", ec))
    throw InputError("--out " + quoteUserBytes(opt.out, 200) +
                     " exists and is not a gapf detect output (no summary.json): the output folder is replaced as a "
                     "whole; give a new or empty folder");
}

// Returns the number of frames given to the detector (the next frame index).
int runImages(const std::vector<fs::path>& files, Runner& run) {
  // Output stems: the file stem, or the whole file name where two inputs share a stem.
  std::map<std::string, int> stem_count;
  for (const auto& f : files) stem_count[f.stem().string()]++;
  int index = 0;
  // The next images are read and decoded while the detector runs on the current one.
  struct Read {
    cv::Mat img;
    std::string why;
  };
  Prefetcher<Read> reader(files.size(), [&files](std::size_t k) {
    Read r;
    r.img = readFrameImage(files[k], r.why);
    return r;
  });
  for (const auto& f : files) {
    Read read = *reader.next();
    std::string why = std::move(read.why);
    cv::Mat img = std::move(read.img);
    if (img.empty()) {
      run.skip(f.string(), -1, why);
      continue;
    }
    Frame fr;
    fr.bgr = img;
    fr.record.index = index++;
    fr.record.source = f.string();
    fr.record.size = img.size();
    fr.stem = stem_count[f.stem().string()] > 1 ? f.filename().string() : f.stem().string();
    run.process(fr);
  }
  return index;
}

// Frame n of the video gets index first_index + n (a video alone: its frame number). Returns the
// next index.
int runVideo(const fs::path& path, Runner& run, int first_index = 0) {
  // FFmpeg first (quiet when the file is not a video); then the other backends that read files,
  // with OpenCV's own logging silenced while they probe (they print exceptions for non-video
  // files). Not CAP_ANY: its camera backends (gPhoto2, DC1394) scan the USB bus for a file name.
  cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) {
    const auto level = cv::utils::logging::getLogLevel();
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    for (const int api : {cv::CAP_GSTREAMER, cv::CAP_OPENCV_MJPEG})
      if (!cap.isOpened()) cap.open(path.string(), api);
    cv::utils::logging::setLogLevel(level);
  }
  if (!cap.isOpened()) throw InputError(path.string() + " is neither an image nor a video OpenCV can open");
  const std::string stem = path.stem().string();
  cv::Mat img;
  int n = 0;
  // A frame the decoder throws on is skipped like an empty one and the stream goes on (a stream
  // that only throws stops after a run of them).
  constexpr int kMaxFailuresInARow = 100;
  for (int failures = 0;; ++n) {
    bool got = false;
    if (const std::string why = frameFailure([&] { got = cap.read(img); }); !why.empty()) {
      run.skip(path.string(), n, "not decodable: " + why);
      if (++failures >= kMaxFailuresInARow) break;
      continue;
    }
    failures = 0;
    if (!got) break;
    if (img.empty()) {
      run.skip(path.string(), n, "empty frame");
      continue;
    }
    Frame fr;
    fr.bgr = img;
    fr.record.index = first_index + n;
    fr.record.source = path.string();
    fr.record.video_frame = n;
    fr.record.size = img.size();
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%06d", n);
    fr.stem = stem + buf;
    run.process(fr);
  }
  return first_index + n;
}

int detectInto(const DetectOptions& opt, const fs::path& input, Runner& run);

int runDetect(const DetectOptions& opt) {
  if (opt.annotate && opt.out.empty()) throw InputError("--annotate needs --out DIR");
  const fs::path input(opt.input);
  std::error_code ec;
  if (!fs::exists(input, ec))
    throw InputError("input " + quoteUserBytes(opt.input, 200) + (ec ? ": " + ec.message() : std::string(" does not exist")));
  detect::ClassMap map;
  if (!opt.class_map.empty()) map = detect::loadClassMap(opt.class_map);
  detect::DetectorConfig cfg;
  if (!opt.config.empty()) {
    if (fs::is_directory(opt.config, ec)) throw InputError("--config: " + opt.config + " is a directory, expected a file");
    cfg = loadConfigFile(opt.config).detector;
  }
  opt.detector.apply(cfg);
  if (!opt.names.empty()) cfg.names_file = opt.names;
  if (opt.imgsz > 0) cfg.input_size = {opt.imgsz, opt.imgsz};
  applyDetectorSpeedOptions(cfg, opt.tiles, opt.threads);
  const detect::Detector det(opt.model, map, cfg);
  if (const auto unl = map.isByName() ? std::vector<std::string>{} : map.unlisted(det.info().class_names);
      !unl.empty()) {
    std::string list;
    for (const auto& n : unl) list += (list.empty() ? "" : ", ") + n;
    log::warn("class map {} does not list {} of the model's classes (discarded): {}", opt.class_map, unl.size(), list);
  }
  std::optional<StagingFolder> stage;
  if (!opt.out.empty()) {
    checkDetectOut(opt);
    stage = stageFolder(opt.out);
  }
  Runner run(opt, det, stage ? stage->staging : fs::path());
  try {
    const int code = detectInto(opt, input, run);
    if (stage) moveFolderIntoPlace(stage->staging, stage->out_dir);
    return code;
  } catch (...) {
    if (stage) fs::remove_all(stage->staging, ec);
    throw;
  }
}

int detectInto(const DetectOptions& opt, const fs::path& input, Runner& run) {
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    // A camera's folder (DJI's DCIM/100MEDIA) holds photos and videos side by side: the images
    // first, in name order, then each video's frames, videos in name order.
    std::vector<fs::path> files, videos;
    for (const auto& e : fs::directory_iterator(input)) {
      // An image name whose status cannot be read (a symlink loop) is listed: reading it fails,
      // and it is skipped and counted with the reason.
      std::error_code status_ec;
      const bool listed = e.is_regular_file(status_ec) || status_ec;
      if (isImageFile(e.path()) && listed) files.push_back(e.path());
      else if (isVideo(e.path()) && listed) videos.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    std::sort(videos.begin(), videos.end());
    if (files.empty() && videos.empty())
      throw InputError("input folder " + opt.input + " holds no images (jpg, png, bmp, tif, webp) and no videos (mp4, mov, avi, mkv)");
    int next = runImages(files, run);
    for (const auto& v : videos) {
      // One video that cannot be opened is skipped with the reason; the folder's other files go on.
      try {
        next = runVideo(v, run, next);
      } catch (const InputError& e) {
        run.skip(v.string(), -1, e.what());
      }
    }
  } else if (isImageFile(input)) {
    runImages({input}, run);
  } else {
    runVideo(input, run);
  }
  return run.finish();
}

}  // namespace

void addDetectCommand(CLI::App& app, CommandContext& ctx) {
  auto opt = std::make_shared<DetectOptions>();
  auto* sub = app.add_subcommand("detect", "Detect trees, poles, signs and buildings (YOLOv8 ONNX) in frames");
  sub->add_option("--model", opt->model, "YOLOv8 detection model (.onnx, as ultralytics exports it), e.g. "
                                         "models/gapf-yolov8n.onnx (the default: the bundled one)");
  sub->add_option("--input", opt->input, "An image, a video, or a folder of images and videos (images first, then each video's frames)")->required();
  sub->add_option("--class-map", opt->class_map,
                  "Class map JSON (model class -> tree|pole|sign|building|discard), e.g. "
                  "detect/class-maps/coco80.json; default: classes named tree/pole/sign/building");
  sub->add_option("--names", opt->names, "Class names file, one per line (overrides the model's metadata)");
  sub->add_option("--out", opt->out, "Output folder: <frame>.json per frame and summary.json "
                                     "(default: JSON Lines on stdout)");
  sub->add_flag("--annotate", opt->annotate, "Also write annotated images to <out>/annotated/");
  opt->detector.add(*sub, detect::DetectorConfig{}, {"keep_discarded"});
  sub->add_option("--config", opt->config,
                  "Configuration JSON: its \"detect\" section sets the detector (detect/README.md \"Settings\"); "
                  "the same file as gapf run's --config");
  opt->detector.add(*sub, detect::DetectorConfig{}, {"conf", "iou"});
  sub->add_option("--imgsz", opt->imgsz,
                  "Run the network at this square input size (multiple of 32) instead of the exported one")
      ->check(CLI::Range(32, 4096));
  addDetectorSpeedOptions(*sub, opt->detector, opt->tiles, opt->threads);
  addQuietFlag(*sub, opt->quiet);
  sub->callback([opt, &ctx] {
    applyQuiet(opt->quiet);
    opt->model = resolveModel(opt->model);  // no --model: the bundled one (gapf/pipeline/resources.hpp)
    ctx.exit_code = runDetect(*opt);
  });
}

}  // namespace gapf::pipeline
