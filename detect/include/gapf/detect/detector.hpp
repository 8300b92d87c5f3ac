#pragma once
// The detector of the pipeline (Section III-B, Eq. 6): a YOLOv8 detection ONNX model run with
// OpenCV DNN, letterboxed input, DFL/anchor decode in C++, class-aware NMS, and the class map that
// keeps Tree, Pole, Sign and Building.
#include "gapf/common/obstacle_class.hpp"
#include "gapf/detect/class_map.hpp"
#include "gapf/detect/decode.hpp"
#include "gapf/detect/letterbox.hpp"
#include "gapf/detect/onnx_model.hpp"
#include "gapf/detect/tiling_config.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gapf::detect {

struct DetectorConfig {
  float conf_threshold = 0.25f;  // minimum class score (after sigmoid) of a detection
  float iou_threshold = 0.45f;   // class-aware NMS IoU
  int max_detections = 300;      // per frame, after NMS (<= 0: no limit)
  bool keep_discarded = false;   // also return classes the class map discards (obstacle_class unset)
  int pad_value = 114;           // letterbox border gray level (ultralytics)
  std::filesystem::path names_file;  // optional: class names, one per line (overrides the metadata)
  // Run the network at another input size (W x H, multiples of 32; empty = as exported). Only for
  // models whose decode head is cut or that end at the raw head; the weights were trained at the
  // exported size, so accuracy may differ. Used for speed (e.g. a 640 export at 320).
  cv::Size input_size;
  // Run each SiLU (Mul(x, Sigmoid(x))) as one activation fused into its convolution (same function,
  // float rounding aside; see README "Speed"). Off: the graph as exported.
  bool fuse_silu = true;
  // Pad the letterboxed frame only up to the next multiple of 32 on its short side (ultralytics'
  // rectangular inference, LetterBox(auto=True)) instead of to the full square input: a 16:9 frame
  // runs at 640x384 rather than 640x640, 40% less work, the objects at the same scale. Not the
  // default: it changes outputs beyond float rounding (less padding around the image border).
  // Models with a decoded (anchor-baked) head always run at their full input.
  bool rect_input = false;
  // Large frames: overlapping tiles, each letterboxed on its own, detections merged (tiling.hpp).
  TilingConfig tiling;
};

struct Detection {
  BoxXYXY box;              // frame pixels, clipped to [0, W] x [0, H]
  float score = 0;          // class score in (0, 1]
  int class_id = 0;         // the model's class index
  std::string class_name;   // the model's class name
  std::optional<ObstacleClass> obstacle_class;  // nullopt: discarded by the class map (Eq. 6)
  bool discarded() const { return !obstacle_class.has_value(); }
};

struct ModelInfo {
  std::filesystem::path path;
  cv::Size input_size;          // W x H the network runs at
  cv::Size exported_size;       // W x H of the export
  HeadLayout layout = HeadLayout::Unknown;
  bool cut = false;             // the stock decode head was cut off before loading
  std::string cut_at;
  int num_classes = 0;
  int reg_max = 16;
  int num_anchors = 0;
  std::vector<int> strides;
  std::vector<std::string> class_names;
  long long opset = 0;
};

struct DetectTiming {
  double preprocess_ms = 0;   // letterbox + blob
  double forward_ms = 0;      // OpenCV DNN forward (tiled: summed over the tiles)
  double postprocess_ms = 0;  // decode + NMS + mapping to frame pixels + class map (+ tile merge)
  int forwards = 1;           // network runs for the frame (tiles + whole frame)
};

// Thread safety: all const member functions may be called concurrently from several threads; the
// forward pass (cv::dnn::Net is not thread-safe) and the decode of its output run under an internal
// mutex, so concurrent calls serialise on it. For parallel inference use one Detector per thread.
class Detector {
 public:
  // Loads the model (see onnx_model.hpp). Throws InputError with a clear message for every model the
  // detector cannot use.
  explicit Detector(const std::filesystem::path& model_path, ClassMap class_map = {},
                    DetectorConfig config = {});
  ~Detector();
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;

  // Detections in an 8-bit frame of any size, by descending score: BGR (3 channels), grey (1) or
  // BGRA (4) -- the latter two converted to BGR first. Throws gapf::InputError for an empty
  // image, a depth other than 8 bit or another channel count.
  std::vector<Detection> detect(const cv::Mat& bgr) const;
  std::vector<Detection> detect(const cv::Mat& bgr, DetectTiming* timing) const;

  // The whole frame letterboxed into one network input, whatever config().tiling says (detect()
  // is this unless tiling applies to the frame; tiling.hpp runs it per tile).
  std::vector<Detection> detectWhole(const cv::Mat& bgr, DetectTiming* timing = nullptr) const;

  // The network output for a frame, as the decoder sees it: CV_32F with dims 1 x C x N (a copy),
  // plus the letterbox used. For tests and tools.
  cv::Mat forwardRaw(const cv::Mat& bgr, Letterbox* letterbox = nullptr) const;

  // The network input blob (1 x 3 x H x W, RGB, 0-1) of a frame: letterbox + BGR->RGB + /255.
  cv::Mat preprocess(const cv::Mat& bgr, Letterbox* letterbox = nullptr) const;

  const ModelInfo& info() const;
  const ClassMap& classMap() const;
  const DetectorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gapf::detect
