#pragma once
// Reading a YOLOv8 detection ONNX model for OpenCV 4.6 DNN.
//
// OpenCV 4.6's ONNX importer cannot load the decode head of an ultralytics export (the Add with the
// anchor grid fails in parseBias, node /model.22/Add; SPEC, last section). So the graph is parsed with
// the ONNX protobuf (libonnx-dev), the head's Split that separates the 4*reg_max DFL channels from the
// nc class channels is found together with the Concat that feeds it, and the graph is cut in memory:
// the Concat's output (1 x (4*reg_max + nc) x N) becomes the graph output, the nodes, initializers and
// value infos only the head needed are dropped, and the serialised bytes go to
// cv::dnn::readNetFromONNX. The DFL and anchor decode then happen in C++ (decode.hpp).
//
// A model without that Split (already ending at the raw head, or with a decoded output OpenCV can
// load) is passed through unchanged; its single output's layout is decided once the net is loaded.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace gapf::detect {

enum class HeadLayout {
  Unknown,  // not cut: decided from the output shape once loaded (see Detector)
  RawDfl,   // 1 x (4*reg_max + nc) x N: DFL bins + class logits
  Decoded,  // 1 x (4 + nc) x N: cx, cy, w, h [input px] + class scores
};
const char* toString(HeadLayout layout);

struct PreparedModel {
  std::filesystem::path path;
  std::string bytes;                 // the (possibly cut) model, serialised, for OpenCV
  std::string input_name;            // "images" in an ultralytics export
  cv::Size input_size;               // W x H, static (after any override)
  cv::Size exported_size;            // W x H as exported
  std::vector<std::string> class_names;  // from metadata "names" (empty if absent)
  std::string task;                  // metadata "task" ("" if absent)
  long long opset = 0;               // default-domain opset
  HeadLayout layout = HeadLayout::Unknown;  // RawDfl if cut
  bool cut = false;
  std::string cut_at;                // name of the Concat whose output is the new graph output
  int reg_max = 16;                  // DFL bins per side (from the Split sizes when cut)
  int split_classes = -1;            // nc from the Split sizes (-1 if not cut)
  std::string output_name;           // the graph output OpenCV will produce
  bool output_from_concat_with_sigmoid = false;  // hint for an uncut model without names
  int silu_fused = 0;                // Mul(x, Sigmoid(x)) pairs rewritten into one SiLU node
};

// Rewrites prepareOnnxModel may apply for OpenCV's sake; each computes the same function (within
// float rounding).
struct GraphRewrites {
  // Mul(x, Sigmoid(x)) -> one SiLU activation (a gapf layer, registered with OpenCV's LayerFactory
  // by the Detector), which OpenCV fuses into the convolution before it.
  bool fuse_silu = false;
};

// Operators OpenCV 4.6's ONNX importer has no layer for, checked for before loading so that the
// message names them (dynamic quantisation: DynamicQuantizeLinear, ConvInteger, MatMulInteger; and a
// few others seen in exports). Anything else OpenCV rejects is reported with OpenCV's own message.
const std::vector<std::string>& unsupportedOperators();

// Reads, checks and (if it has the stock decode head) cuts the model. Throws InputError for a missing
// or unreadable file, a file that is not ONNX, dynamic / non-3-channel / not-multiple-of-32 input
// dims, a model task other than "detect", and unsupported operators in the part that will run.
// input_size_override (W x H, multiples of 32; empty = the model's own) rewrites the input dims of
// the graph: the head's Reshapes are [1, C, -1] in ultralytics exports, so the cut network runs at
// any such size (the Detector checks the anchor count it then produces).
PreparedModel prepareOnnxModel(const std::filesystem::path& path, cv::Size input_size_override = {},
                               const GraphRewrites& rewrites = {});

}  // namespace gapf::detect
