#pragma once
// Rewrites of the ONNX graph (in memory, before OpenCV reads it) that let OpenCV 4.6 DNN run the
// same function faster, and the layer they rely on. Internal to gapf::detect.
#include <onnx/onnx_pb.h>

namespace gapf::detect::internal {

// The op type the SiLU rewrite emits; OpenCV creates it through cv::dnn::LayerFactory.
inline constexpr const char* kSiluOp = "GapfSiLU";

// Replaces each y = Mul(x, Sigmoid(x)) whose Sigmoid feeds only that Mul by one node
// y = GapfSiLU(x). OpenCV 4.6 imports SiLU as a Convolution with two consumers (Sigmoid and Mul),
// so it fuses neither, and its Sigmoid is a scalar exp per element; a single activation after the
// convolution is fused into it (one pass over the output while it is in cache). Returns how many.
int fuseSilu(onnx::GraphProto& g);

// Registers kSiluOp with cv::dnn::LayerFactory (once per process): an ActivationLayer computing
// x / (1 + exp(-x)) with OpenCV's vectorised cv::hal::exp32f.
void registerSiluLayer();

}  // namespace gapf::detect::internal
