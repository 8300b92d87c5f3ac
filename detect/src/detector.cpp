#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/params.hpp"

#include "gapf/common/log.hpp"
#include "gapf/detect/class_names.hpp"
#include "gapf/detect/nms.hpp"
#include "gapf/detect/tiling.hpp"
#include "opencv_graph.hpp"

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <regex>
#include <stdexcept>

namespace gapf::detect {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string shapeOf(const cv::Mat& m) {
  std::string s;
  for (int i = 0; i < m.dims; ++i) s += (i ? "x" : "") + std::to_string(m.size[i]);
  return s;
}

// OpenCV's importer messages are long; pull out the operator it could not create, if that is it.
std::string explainOpenCvError(const cv::Exception& e) {
  std::smatch m;
  const std::string what = e.what();
  static const std::regex type_re(R"(of type \"([A-Za-z0-9_]+)\")");
  if (std::regex_search(what, m, type_re)) {
    return "operator " + m[1].str() + " is not supported by OpenCV 4.6 DNN (" + e.err + ")";
  }
  return e.err.empty() ? what : e.err + (e.func.empty() ? "" : " in " + e.func);
}

}  // namespace

struct Detector::Impl {
  mutable cv::dnn::Net net;
  mutable std::mutex mutex;  // cv::dnn::Net::forward is not thread-safe
  ModelInfo info;
  ClassMap class_map;
  DetectorConfig config;
  std::string input_name;
  std::string output_layer;
  AnchorGrid grid;
  mutable std::map<std::pair<int, int>, AnchorGrid> rect_grids;  // rect_input: grid per input size (under mutex)
  std::vector<std::uint8_t> keep_class;                // per model class: decode it at all
  std::vector<std::optional<ObstacleClass>> targets;  // per model class: Eq. 6 mapping

  cv::Mat toBgr(const cv::Mat& image) const {
    if (image.empty()) throw InputError("detect: empty image");
    if (image.depth() != CV_8U) throw InputError("detect: expected an 8-bit image");
    if (image.channels() == 3) return image;
    cv::Mat bgr;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    else throw InputError("detect: expected a 1-, 3- or 4-channel image");
    return bgr;
  }

  // The network input for a frame: the model's, or with rect_input the letterboxed frame padded up
  // to multiples of the largest stride only.
  cv::Size inputFor(cv::Size frame) const {
    if (!config.rect_input || info.layout != HeadLayout::RawDfl) return info.input_size;
    const Letterbox full = computeLetterbox(frame, info.input_size);
    const int s = info.strides.empty() ? 32 : info.strides.back();
    auto up = [s](int v) { return (v + s - 1) / s * s; };
    return {std::min(info.input_size.width, up(full.resized.width)),
            std::min(info.input_size.height, up(full.resized.height))};
  }

  const AnchorGrid& gridFor(cv::Size input) const {
    if (input == info.input_size) return grid;
    auto [it, added] = rect_grids.try_emplace({input.width, input.height});
    if (added) it->second = makeAnchorGrid(input, info.strides);
    return it->second;
  }

  cv::Mat blob(const cv::Mat& image, Letterbox& lb) const {
    const cv::Mat bgr = toBgr(image);
    lb = computeLetterbox(bgr.size(), inputFor(bgr.size()));
    cv::Mat boxed;
    applyLetterbox(bgr, lb, boxed, config.pad_value);
    // BGR -> RGB and /255, NCHW float: what ultralytics feeds its exports.
    return cv::dnn::blobFromImage(boxed, 1.0 / 255.0, cv::Size(), cv::Scalar(), /*swapRB=*/true,
                                  /*crop=*/false, CV_32F);
  }

  // Runs the net; `use` sees the output while the lock is held (the Mat aliases the net's memory).
  template <typename F>
  void forward(const cv::Mat& input_blob, F&& use) const {
    std::lock_guard<std::mutex> lock(mutex);
    net.setInput(input_blob, input_name);
    cv::Mat out;
    try {
      out = net.forward(output_layer);
    } catch (const cv::Exception& e) {
      throw InputError("OpenCV DNN forward failed for model " + info.path.string() + ": " + explainOpenCvError(e));
    }
    use(out);
  }

  // Under the forward mutex (gridFor caches).
  std::vector<Candidate> decode(const cv::Mat& out, cv::Size input) const {
    const float* data = out.ptr<float>();
    if (info.layout == HeadLayout::RawDfl) {
      const AnchorGrid& g = gridFor(input);
      if (out.dims != 3 || out.size[2] != static_cast<int>(g.size())) {
        throw InputError("model " + info.path.string() + ": output " + shapeOf(out) + " does not match the " +
                         std::to_string(g.size()) + " anchors of input " + std::to_string(input.width) + "x" +
                         std::to_string(input.height));
      }
      return decodeRawHead(data, info.num_classes, g, config.conf_threshold, info.reg_max, keep_class);
    }
    return decodeDecodedHead(data, info.num_classes, info.num_anchors, config.conf_threshold, keep_class);
  }
};

Detector::Detector(const std::filesystem::path& model_path, ClassMap class_map, DetectorConfig config)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.class_map = std::move(class_map);
  d.config = config;
  checkParams(config, "detector");  // the declared ranges (params.cpp): an InputError naming the key
  GraphRewrites rewrites;
  rewrites.fuse_silu = config.fuse_silu;
  if (rewrites.fuse_silu) internal::registerSiluLayer();
  PreparedModel pm = prepareOnnxModel(model_path, config.input_size, rewrites);
  const std::string p = model_path.string();
  std::vector<std::string> names = pm.class_names;
  if (!config.names_file.empty()) names = readNamesFile(config.names_file);

  {
    // The importer logs its own ERROR lines before throwing; the exception carries the same text,
    // which goes into our message, so OpenCV's log is muted while it reads.
    const auto level = cv::utils::logging::getLogLevel();
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
      d.net = cv::dnn::readNetFromONNX(pm.bytes.data(), pm.bytes.size());
    } catch (const cv::Exception& e) {
      cv::utils::logging::setLogLevel(level);
      throw InputError("OpenCV 4.6 DNN cannot load model " + p + ": " + explainOpenCvError(e));
    }
    cv::utils::logging::setLogLevel(level);
  }
  if (d.net.empty()) throw InputError("OpenCV DNN loaded an empty network from " + p);
  d.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  d.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const auto outs = d.net.getUnconnectedOutLayersNames();
  if (outs.size() != 1) {
    throw InputError("model " + p + " has " + std::to_string(outs.size()) +
                      " outputs after loading; a YOLOv8 detector has one");
  }
  d.output_layer = outs[0];
  d.input_name = pm.input_name;
  d.info.path = model_path;
  d.info.input_size = pm.input_size;
  d.info.exported_size = pm.exported_size;
  d.info.cut = pm.cut;
  d.info.cut_at = pm.cut_at;
  d.info.opset = pm.opset;
  d.info.reg_max = pm.reg_max;

  // One forward on a gray frame gives the output shape, which decides (or confirms) the layout.
  const cv::Mat probe = cv::dnn::blobFromImage(
      cv::Mat(pm.input_size, CV_8UC3, cv::Scalar::all(config.pad_value)), 1.0 / 255.0, cv::Size(), cv::Scalar(),
      true, false, CV_32F);
  int channels = 0, anchors = 0;
  std::string found;
  try {
    d.forward(probe, [&](const cv::Mat& out) {
      found = shapeOf(out);
      if (out.dims == 3 && out.size[0] == 1) {
        channels = out.size[1];
        anchors = out.size[2];
      }
    });
  } catch (const InputError& e) {
    if (pm.input_size == pm.exported_size) throw;
    throw InputError(std::string(e.what()) + " (at the overridden input size " + std::to_string(pm.input_size.width) +
                      "x" + std::to_string(pm.input_size.height) + "; the model may have its input size baked in)");
  }
  const int W = pm.input_size.width, H = pm.input_size.height;
  const int expected_n = anchorCount(pm.input_size, {8, 16, 32});
  const std::string size_text = std::to_string(W) + "x" + std::to_string(H);
  auto layoutError = [&](const std::string& expected) {
    return InputError("model " + p + ": output '" + pm.output_name + "' has shape " + found +
                       ", which is not a YOLOv8 detection layout; expected " + expected + " (N = " +
                       std::to_string(expected_n) + " anchors for a " + size_text + " input, strides 8/16/32)" +
                       (pm.input_size == pm.exported_size
                            ? std::string()
                            : "; the model was exported at " + std::to_string(pm.exported_size.width) + "x" +
                                  std::to_string(pm.exported_size.height) +
                                  " and does not run at another input size"));
  };
  const int dfl = 4 * pm.reg_max;
  std::string expected = names.empty() ? "1x(4+nc)xN or 1x(" + std::to_string(dfl) + "+nc)xN"
                                       : "1x" + std::to_string(4 + names.size()) + "xN (decoded) or 1x" +
                                             std::to_string(dfl + names.size()) + "xN (raw head) for its " +
                                             std::to_string(names.size()) + " class names";
  if (pm.cut) {
    expected = "1x" + (pm.split_classes > 0 ? std::to_string(dfl + pm.split_classes) : std::to_string(dfl) + "+nc") +
               "xN at the head's Concat '" + pm.cut_at + "'";
  }
  if (channels <= 0 || anchors <= 0) throw layoutError(expected);
  auto strides = stridesForAnchorCount(pm.input_size, anchors);
  if (!strides) throw layoutError(expected);

  HeadLayout layout = pm.layout;
  int nc = 0;
  if (pm.cut) {
    nc = channels - dfl;
    if (nc <= 0 || (pm.split_classes > 0 && nc != pm.split_classes)) throw layoutError(expected);
  } else if (!names.empty()) {
    const int n_names = static_cast<int>(names.size());
    if (channels == 4 + n_names) layout = HeadLayout::Decoded;
    else if (channels == 64 + n_names) layout = HeadLayout::RawDfl;
    else throw layoutError(expected);
    nc = n_names;
  } else {
    // No names: an output ending in Concat(.., Sigmoid) is decoded; else more than 64 channels = raw.
    layout = (channels > 64 && !pm.output_from_concat_with_sigmoid) ? HeadLayout::RawDfl : HeadLayout::Decoded;
    nc = layout == HeadLayout::RawDfl ? channels - 64 : channels - 4;
    if (nc <= 0) throw layoutError(expected);
    log::warn("model {}: no class names in its metadata and no names file; guessed a {} head with {} classes",
              p, toString(layout), nc);
  }
  if (names.empty()) {
    for (int i = 0; i < nc; ++i) names.push_back("class" + std::to_string(i));
  } else if (static_cast<int>(names.size()) != nc) {
    throw InputError("model " + p + ": " + std::to_string(names.size()) + " class names (" +
                      (config.names_file.empty() ? std::string("metadata 'names'") : config.names_file.string()) +
                      ") but the head has " + std::to_string(nc) + " classes");
  }
  if (layout == HeadLayout::Decoded && pm.input_size != pm.exported_size) {
    throw InputError("model " + p + ": its output is already decoded (anchor grid baked in), so it cannot run at "
                      "another input size; drop the input size override or re-export at the size you want");
  }
  d.info.layout = layout;
  d.info.num_classes = nc;
  d.info.num_anchors = anchors;
  d.info.strides = *strides;
  d.info.class_names = names;
  if (layout == HeadLayout::RawDfl) d.grid = makeAnchorGrid(pm.input_size, *strides);

  d.targets.resize(nc);
  d.keep_class.assign(nc, 1);
  int kept = 0;
  for (int c = 0; c < nc; ++c) {
    d.targets[c] = d.class_map.map(names[c]);
    if (!d.targets[c] && !config.keep_discarded) d.keep_class[c] = 0;
    kept += d.targets[c].has_value();
  }
  if (kept == 0) {
    log::warn("model {}: the class map{} maps none of its {} classes to tree/pole/sign/building; every "
              "detection will be discarded", p, d.class_map.source.empty() ? "" : " " + d.class_map.source, nc);
  }
  log::info("detector: {} ({}x{}, {} head{}, {} classes, {} anchors, opset {})", p, W, H, toString(layout),
            pm.cut ? ", decode head cut at '" + pm.cut_at + "'" : std::string(), nc, anchors, pm.opset);
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

const ModelInfo& Detector::info() const { return impl_->info; }
const ClassMap& Detector::classMap() const { return impl_->class_map; }
const DetectorConfig& Detector::config() const { return impl_->config; }

cv::Mat Detector::preprocess(const cv::Mat& bgr, Letterbox* letterbox) const {
  Letterbox lb;
  cv::Mat b = impl_->blob(bgr, lb);
  if (letterbox) *letterbox = lb;
  return b;
}

cv::Mat Detector::forwardRaw(const cv::Mat& bgr, Letterbox* letterbox) const {
  Letterbox lb;
  const cv::Mat b = impl_->blob(bgr, lb);
  cv::Mat copy;
  impl_->forward(b, [&](const cv::Mat& out) { copy = out.clone(); });
  if (letterbox) *letterbox = lb;
  return copy;
}

std::vector<Detection> Detector::detect(const cv::Mat& bgr) const { return detect(bgr, nullptr); }

std::vector<Detection> Detector::detect(const cv::Mat& bgr, DetectTiming* timing) const {
  if (impl_->config.tiling.mode != TilingConfig::Mode::Off && !bgr.empty())
    return detectTiled(*this, bgr, impl_->config.tiling, timing);
  return detectWhole(bgr, timing);
}

std::vector<Detection> Detector::detectWhole(const cv::Mat& bgr, DetectTiming* timing) const {
  const Impl& d = *impl_;
  auto t0 = Clock::now();
  Letterbox lb;
  const cv::Mat b = d.blob(bgr, lb);
  const double pre = msSince(t0);

  double fwd = 0;
  std::vector<Candidate> cands;
  auto t1 = Clock::now();
  d.forward(b, [&](const cv::Mat& out) {
    fwd = msSince(t1);
    t1 = Clock::now();
    cands = d.decode(out, lb.input_size);
  });
  double post = msSince(t1);

  auto t2 = Clock::now();
  const std::vector<int> keep = nmsClassAware(cands, d.config.iou_threshold, d.config.max_detections);
  std::vector<Detection> dets;
  dets.reserve(keep.size());
  const float W = static_cast<float>(lb.frame_size.width), H = static_cast<float>(lb.frame_size.height);
  for (int k : keep) {
    const Candidate& c = cands[k];
    Detection det;
    const cv::Point2d p1 = lb.toFrame({c.box.x1, c.box.y1});
    const cv::Point2d p2 = lb.toFrame({c.box.x2, c.box.y2});
    det.box = {std::clamp(static_cast<float>(p1.x), 0.f, W), std::clamp(static_cast<float>(p1.y), 0.f, H),
               std::clamp(static_cast<float>(p2.x), 0.f, W), std::clamp(static_cast<float>(p2.y), 0.f, H)};
    det.score = c.score;
    det.class_id = c.class_id;
    det.class_name = d.info.class_names[c.class_id];
    det.obstacle_class = d.targets[c.class_id];
    dets.push_back(std::move(det));
  }
  post += msSince(t2);
  if (timing) *timing = {pre, fwd, post, 1};
  return dets;
}

}  // namespace gapf::detect
