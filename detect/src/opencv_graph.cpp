#include "opencv_graph.hpp"

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/dnn/all_layers.hpp>
#include <opencv2/dnn/layer.details.hpp>
#include <opencv2/dnn/shape_utils.hpp>

#include <algorithm>
#include <mutex>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace gapf::detect::internal {

int fuseSilu(onnx::GraphProto& g) {
  std::unordered_map<std::string, int> uses;  // tensor -> number of node inputs reading it
  for (const auto& n : g.node())
    for (const auto& in : n.input()) ++uses[in];
  std::unordered_set<std::string> graph_outputs;
  for (const auto& o : g.output()) graph_outputs.insert(o.name());
  std::unordered_map<std::string, int> sigmoid_of;  // Sigmoid output -> node index
  for (int i = 0; i < g.node_size(); ++i) {
    const auto& n = g.node(i);
    if (n.op_type() == "Sigmoid" && n.domain().empty() && n.input_size() == 1 && n.output_size() == 1 &&
        uses[n.output(0)] == 1 && !graph_outputs.count(n.output(0)))
      sigmoid_of[n.output(0)] = i;
  }
  std::vector<char> drop(g.node_size(), 0);
  int fused = 0;
  for (int i = 0; i < g.node_size(); ++i) {
    auto& n = *g.mutable_node(i);
    if (n.op_type() != "Mul" || !n.domain().empty() || n.input_size() != 2 || n.output_size() != 1) continue;
    for (int k = 0; k < 2; ++k) {
      auto it = sigmoid_of.find(n.input(k));
      if (it == sigmoid_of.end() || g.node(it->second).input(0) != n.input(1 - k)) continue;
      const std::string x = n.input(1 - k);
      drop[it->second] = 1;
      n.set_op_type(kSiluOp);
      n.clear_input();
      n.add_input(x);
      n.clear_attribute();
      ++fused;
      break;
    }
  }
  if (fused == 0) return 0;
  std::vector<onnx::NodeProto> nodes;
  nodes.reserve(g.node_size());
  for (int i = 0; i < g.node_size(); ++i)
    if (!drop[i]) nodes.push_back(std::move(*g.mutable_node(i)));
  g.clear_node();
  for (auto& n : nodes) *g.add_node() = std::move(n);
  return fused;
}

namespace {

// y = x / (1 + exp(-x)) (SiLU, Swish with beta 1), in chunks so that exp runs through OpenCV's
// SIMD exp32f on a small stack buffer. Safe in place (src == dst): each chunk is read before written.
void siluSpan(const float* src, float* dst, int n) {
  constexpr int kChunk = 256;
  float e[kChunk];
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    const int m = std::min(kChunk, n - i0);
    for (int i = 0; i < m; ++i) e[i] = -src[i0 + i];
    cv::hal::exp32f(e, e, m);
    for (int i = 0; i < m; ++i) dst[i0 + i] = src[i0 + i] / (1.f + e[i]);
  }
}

class SiluLayer final : public cv::dnn::ActivationLayer {
 public:
  explicit SiluLayer(const cv::dnn::LayerParams& params) { setParamsFrom(params); }

  static cv::Ptr<cv::dnn::Layer> create(cv::dnn::LayerParams& params) { return cv::makePtr<SiluLayer>(params); }

  bool supportBackend(int backend_id) override { return backend_id == cv::dnn::DNN_BACKEND_OPENCV; }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, const int required_outputs,
                       std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>& internals) const override {
    cv::dnn::Layer::getMemoryShapes(inputs, required_outputs, outputs, internals);
    return true;  // elementwise: may run in place
  }

  void forward(cv::InputArrayOfArrays inputs_arr, cv::OutputArrayOfArrays outputs_arr,
               cv::OutputArrayOfArrays) override {
    std::vector<cv::Mat> inputs, outputs;
    inputs_arr.getMatVector(inputs);
    outputs_arr.getMatVector(outputs);
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      CV_Assert(inputs[k].type() == CV_32F && inputs[k].isContinuous() && outputs[k].isContinuous() &&
                inputs[k].total() == outputs[k].total());
      const float* src = inputs[k].ptr<float>();
      float* dst = outputs[k].ptr<float>();
      const std::size_t total = inputs[k].total();
      // Plane-sized stripes across OpenCV's threads, as its own elementwise layers do.
      const int stripes = std::max(1, std::min(cv::getNumThreads(), static_cast<int>(total / 4096)));
      cv::parallel_for_(cv::Range(0, stripes), [&](const cv::Range& r) {
        const std::size_t a = total * r.start / stripes, b = total * r.end / stripes;
        siluSpan(src + a, dst + a, static_cast<int>(b - a));
      }, stripes);
    }
  }

  // Fused into the preceding convolution: channels [cn0, cn1), `len` values each, planes apart.
  void forwardSlice(const float* src, float* dst, int len, std::size_t plane, int cn0, int cn1) const override {
    for (int c = cn0; c < cn1; ++c, src += plane, dst += plane) siluSpan(src, dst, len);
  }

  std::int64_t getFLOPS(const std::vector<cv::dnn::MatShape>& inputs,
                        const std::vector<cv::dnn::MatShape>&) const override {
    std::int64_t flops = 0;
    for (const auto& s : inputs) flops += 3 * cv::dnn::total(s);
    return flops;
  }
};

}  // namespace

void registerSiluLayer() {
  static std::once_flag once;
  std::call_once(once, [] { cv::dnn::LayerFactory::registerLayer(kSiluOp, SiluLayer::create); });
}

}  // namespace gapf::detect::internal
