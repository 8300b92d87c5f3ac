#include "gapf/common/input_error.hpp"
#include "gapf/detect/onnx_model.hpp"

#include "gapf/common/log.hpp"
#include "gapf/detect/class_names.hpp"
#include "opencv_graph.hpp"

#include <onnx/onnx_pb.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <optional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace gapf::detect {

namespace fs = std::filesystem;

const char* toString(HeadLayout layout) {
  switch (layout) {
    case HeadLayout::RawDfl: return "raw-dfl";
    case HeadLayout::Decoded: return "decoded";
    default: return "unknown";
  }
}

const std::vector<std::string>& unsupportedOperators() {
  // Checked against Debian 12's OpenCV 4.6.0 ("Can't create layer ... of type ..."): dynamic
  // quantisation (onnxruntime quantize_dynamic) and operators of post-processing heads.
  static const std::vector<std::string> ops{
      "DynamicQuantizeLinear", "ConvInteger", "MatMulInteger", "NonMaxSuppression", "TopK",
      "NonZero", "Einsum", "LayerNormalization", "GridSample", "Mod", "Trilu", "Loop", "If", "Scan"};
  return ops;
}

namespace {

std::string readModelFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("model file " + path.string() + " does not exist");
  if (fs::is_directory(path, ec)) throw InputError("model path " + path.string() + " is a directory, not an .onnx file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open model file " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in.good() && !in.eof()) throw InputError("cannot read model file " + path.string());
  return ss.str();
}

std::string shapeString(const onnx::TypeProto& type) {
  if (!type.has_tensor_type() || !type.tensor_type().has_shape()) return "?";
  std::string s;
  for (const auto& d : type.tensor_type().shape().dim()) {
    if (!s.empty()) s += "x";
    if (d.has_dim_value()) s += std::to_string(d.dim_value());
    else if (d.has_dim_param() && !d.dim_param().empty()) s += d.dim_param();
    else s += "?";
  }
  return s;
}

// Values of a 1-D int64 tensor given as an initializer or a Constant node's output.
std::optional<std::vector<long long>> constantInts(const onnx::GraphProto& g, const std::string& name) {
  auto fromTensor = [](const onnx::TensorProto& t) -> std::optional<std::vector<long long>> {
    std::vector<long long> v;
    if (t.data_type() != onnx::TensorProto::INT64) return std::nullopt;
    if (t.int64_data_size() > 0) {
      v.assign(t.int64_data().begin(), t.int64_data().end());
    } else if (t.has_raw_data()) {
      const std::string& raw = t.raw_data();
      v.resize(raw.size() / sizeof(long long));
      std::memcpy(v.data(), raw.data(), v.size() * sizeof(long long));
    }
    return v;
  };
  for (const auto& init : g.initializer()) {
    if (init.name() == name) return fromTensor(init);
  }
  for (const auto& node : g.node()) {
    if (node.op_type() == "Constant" && node.output_size() == 1 && node.output(0) == name) {
      for (const auto& a : node.attribute()) {
        if (a.name() == "value" && a.has_t()) return fromTensor(a.t());
        if (a.name() == "value_ints") return std::vector<long long>(a.ints().begin(), a.ints().end());
      }
    }
  }
  return std::nullopt;
}

long long intAttribute(const onnx::NodeProto& node, const std::string& name, long long fallback) {
  for (const auto& a : node.attribute()) {
    if (a.name() == name) return a.i();
  }
  return fallback;
}

struct HeadSplit {
  const onnx::NodeProto* split = nullptr;
  const onnx::NodeProto* concat = nullptr;
  std::vector<long long> sizes;  // may be empty if not constant
};

// The stock head: Split(axis 1, two outputs) whose input is a Concat along the anchor axis (2 or -1)
// -- x_cat of Detect -- and whose first part is 4 * reg_max channels. The backbone's C2f splits are
// fed by Convs, so they never match. The last match (closest to the outputs) wins.
std::optional<HeadSplit> findHeadSplit(const onnx::GraphProto& g) {
  std::unordered_map<std::string, const onnx::NodeProto*> producer;
  for (const auto& node : g.node()) {
    for (const auto& o : node.output()) producer[o] = &node;
  }
  std::optional<HeadSplit> found;
  for (const auto& node : g.node()) {
    if (node.op_type() != "Split" || node.output_size() != 2 || node.input_size() < 1) continue;
    if (intAttribute(node, "axis", 0) != 1) continue;
    auto it = producer.find(node.input(0));
    if (it == producer.end() || it->second->op_type() != "Concat") continue;
    const long long axis = intAttribute(*it->second, "axis", 0);
    if (axis != 2 && axis != -1) continue;
    HeadSplit hs;
    hs.split = &node;
    hs.concat = it->second;
    for (const auto& a : node.attribute()) {
      if (a.name() == "split") hs.sizes.assign(a.ints().begin(), a.ints().end());
    }
    if (hs.sizes.empty() && node.input_size() >= 2) {
      if (auto v = constantInts(g, node.input(1))) hs.sizes = *v;
    }
    if (!hs.sizes.empty() && (hs.sizes.size() != 2 || hs.sizes[0] <= 0 || hs.sizes[0] % 4 != 0 || hs.sizes[1] <= 0)) {
      continue;
    }
    found = hs;
  }
  return found;
}

// Keeps the nodes (and the initializers, inputs and value infos they use) that `output` depends on,
// and makes `output` the only graph output, with the given shape.
void cutGraph(onnx::GraphProto& g, const std::string& output, const std::vector<long long>& dims,
              const std::string& image_input) {
  std::unordered_map<std::string, int> producer;
  for (int i = 0; i < g.node_size(); ++i) {
    for (const auto& o : g.node(i).output()) producer[o] = i;
  }
  std::vector<char> keep(g.node_size(), 0);
  std::unordered_set<std::string> used{output};
  std::vector<std::string> stack{output};
  while (!stack.empty()) {
    const std::string t = stack.back();
    stack.pop_back();
    auto it = producer.find(t);
    if (it == producer.end() || keep[it->second]) continue;
    keep[it->second] = 1;
    for (const auto& in : g.node(it->second).input()) {
      if (!in.empty() && used.insert(in).second) stack.push_back(in);
    }
  }
  onnx::GraphProto cut;
  cut.set_name(g.name());
  for (int i = 0; i < g.node_size(); ++i) {
    if (keep[i]) *cut.add_node() = g.node(i);
  }
  for (const auto& init : g.initializer()) {
    if (used.count(init.name())) *cut.add_initializer() = init;
  }
  for (const auto& in : g.input()) {
    if (in.name() == image_input || used.count(in.name())) *cut.add_input() = in;
  }
  std::unordered_set<std::string> produced;
  for (const auto& node : cut.node()) {
    for (const auto& o : node.output()) produced.insert(o);
  }
  for (const auto& vi : g.value_info()) {
    if (produced.count(vi.name()) && vi.name() != output) *cut.add_value_info() = vi;
  }
  // OpenCV 4.6 requires every graph output to carry a shape (dumpValueInfoProto).
  auto* out = cut.add_output();
  out->set_name(output);
  auto* tt = out->mutable_type()->mutable_tensor_type();
  tt->set_elem_type(onnx::TensorProto::FLOAT);
  for (long long d : dims) {
    auto* dim = tt->mutable_shape()->add_dim();
    if (d > 0) dim->set_dim_value(d);
    else dim->set_dim_param("anchors");
  }
  g.Swap(&cut);
}

// torch.onnx writes Identity nodes to alias shared initializers; OpenCV 4.6 cannot import an Identity
// whose input is a constant (getMemoryShapes asserts), so such Identities become initializers.
int foldConstantIdentities(onnx::GraphProto& g) {
  std::unordered_map<std::string, int> init_index;
  for (int i = 0; i < g.initializer_size(); ++i) init_index[g.initializer(i).name()] = i;
  int folded = 0;
  std::vector<onnx::NodeProto> nodes(g.node().begin(), g.node().end());
  g.clear_node();
  for (auto& node : nodes) {
    if (node.op_type() == "Identity" && node.input_size() == 1 && node.output_size() == 1) {
      auto it = init_index.find(node.input(0));
      if (it != init_index.end()) {
        onnx::TensorProto copy = g.initializer(it->second);
        copy.set_name(node.output(0));
        *g.add_initializer() = copy;
        init_index[node.output(0)] = g.initializer_size() - 1;
        ++folded;
        continue;
      }
    }
    *g.add_node() = std::move(node);
  }
  return folded;
}

void checkOperators(const onnx::GraphProto& g, const fs::path& path) {
  std::map<std::string, std::pair<int, std::string>> bad;  // op -> (count, first node name)
  const auto& list = unsupportedOperators();
  for (const auto& node : g.node()) {
    const bool custom_domain = !node.domain().empty() && node.domain() != "ai.onnx";
    const bool listed = std::find(list.begin(), list.end(), node.op_type()) != list.end();
    if (!custom_domain && !listed) continue;
    const std::string op = custom_domain ? node.domain() + "::" + node.op_type() : node.op_type();
    auto& entry = bad[op];
    if (entry.first++ == 0) entry.second = node.name().empty() ? node.output(0) : node.name();
  }
  if (bad.empty()) return;
  std::string msg = "model " + path.string() + " uses operators OpenCV 4.6 DNN cannot run: ";
  bool first = true;
  bool dynamic_quant = false;
  for (const auto& [op, e] : bad) {
    msg += (first ? "" : ", ") + op + " (" + std::to_string(e.first) + " node" +
           (e.first == 1 ? "" : "s") + ", e.g. '" + e.second + "')";
    first = false;
    dynamic_quant = dynamic_quant || op == "DynamicQuantizeLinear" || op == "ConvInteger" ||
                    op == "MatMulInteger";
  }
  if (dynamic_quant) {
    msg += "; dynamically quantised models are not supported: use the FP32 export";
  }
  throw InputError(msg);
}

}  // namespace

PreparedModel prepareOnnxModel(const fs::path& path, cv::Size input_size_override, const GraphRewrites& rewrites) {
  const std::string bytes = readModelFile(path);
  onnx::ModelProto model;
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX) ||
      !model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    throw InputError("model file " + path.string() + " is not an ONNX model (protobuf parse failed)");
  }
  if (!model.has_graph() || model.graph().node_size() == 0) {
    throw InputError("model file " + path.string() + " is not an ONNX model (no graph)");
  }
  PreparedModel pm;
  pm.path = path;
  for (const auto& op : model.opset_import()) {
    if (op.domain().empty() || op.domain() == "ai.onnx") pm.opset = op.version();
  }
  if (pm.opset > 17) {
    log::warn("model {}: opset {} is newer than the 12-17 this detector was tested with", path.string(), pm.opset);
  }
  for (const auto& p : model.metadata_props()) {
    if (p.key() == "names") pm.class_names = parseNamesLiteral(p.value(), path.string() + " metadata 'names'");
    if (p.key() == "task") pm.task = p.value();
  }
  if (!pm.task.empty() && pm.task != "detect") {
    throw InputError("model " + path.string() + " is a YOLOv8 '" + pm.task +
                      "' model (metadata task); a detection model (task 'detect') is expected");
  }

  onnx::GraphProto& g = *model.mutable_graph();
  std::unordered_set<std::string> init_names;
  for (const auto& init : g.initializer()) init_names.insert(init.name());
  const onnx::ValueInfoProto* input = nullptr;
  for (const auto& in : g.input()) {
    if (init_names.count(in.name())) continue;  // IR < 4 lists initializers as inputs
    if (input) {
      throw InputError("model " + path.string() + " has more than one input ('" + input->name() + "', '" +
                        in.name() + "'); a YOLOv8 detector has one image input 1x3xHxW");
    }
    input = &in;
  }
  if (!input) throw InputError("model " + path.string() + " has no image input");
  pm.input_name = input->name();
  const std::string in_shape = shapeString(input->type());
  if (!input->type().has_tensor_type() || !input->type().tensor_type().has_shape() ||
      input->type().tensor_type().shape().dim_size() != 4) {
    throw InputError("model " + path.string() + ": input '" + pm.input_name + "' has shape " + in_shape +
                      "; expected 1x3xHxW");
  }
  auto* in_dims = g.mutable_input();
  onnx::ValueInfoProto* in_mut = nullptr;
  for (auto& in : *in_dims) {
    if (in.name() == pm.input_name) in_mut = &in;
  }
  auto* shape = in_mut->mutable_type()->mutable_tensor_type()->mutable_shape();
  auto dimValue = [&](int i) -> long long {
    const auto& d = shape->dim(i);
    return d.has_dim_value() ? d.dim_value() : 0;
  };
  if (dimValue(2) <= 0 || dimValue(3) <= 0) {
    throw InputError("model " + path.string() + ": input '" + pm.input_name + "' has dynamic size " + in_shape +
                      "; export the model with a static image size (ultralytics: export(format='onnx', "
                      "imgsz=640, dynamic=False))");
  }
  if (dimValue(1) != 3) {
    throw InputError("model " + path.string() + ": input '" + pm.input_name + "' has shape " + in_shape +
                      "; expected 3 colour channels (1x3xHxW)");
  }
  if (dimValue(0) <= 0) shape->mutable_dim(0)->set_dim_value(1);  // dynamic batch: we feed one frame
  if (dimValue(0) != 1) {
    throw InputError("model " + path.string() + ": input batch size is " + std::to_string(dimValue(0)) +
                      " (shape " + in_shape + "); export with batch 1");
  }
  pm.input_size = {static_cast<int>(dimValue(3)), static_cast<int>(dimValue(2))};
  pm.exported_size = pm.input_size;
  if (pm.input_size.width % 32 != 0 || pm.input_size.height % 32 != 0) {
    throw InputError("model " + path.string() + ": input size " + std::to_string(pm.input_size.width) + "x" +
                      std::to_string(pm.input_size.height) +
                      " (WxH) is not a multiple of 32, the largest YOLOv8 stride");
  }
  if (!input_size_override.empty() && input_size_override != pm.input_size) {
    if (input_size_override.width % 32 != 0 || input_size_override.height % 32 != 0) {
      throw InputError("input size override " + std::to_string(input_size_override.width) + "x" +
                        std::to_string(input_size_override.height) + " is not a multiple of 32");
    }
    pm.input_size = input_size_override;
    shape->mutable_dim(2)->set_dim_value(pm.input_size.height);
    shape->mutable_dim(3)->set_dim_value(pm.input_size.width);
  }

  if (auto head = findHeadSplit(g)) {
    pm.cut = true;
    pm.layout = HeadLayout::RawDfl;
    pm.cut_at = head->concat->name().empty() ? head->concat->output(0) : head->concat->name();
    pm.output_name = head->concat->output(0);
    long long channels = 0;
    if (!head->sizes.empty()) {
      pm.reg_max = static_cast<int>(head->sizes[0] / 4);
      pm.split_classes = static_cast<int>(head->sizes[1]);
      channels = head->sizes[0] + head->sizes[1];
    }
    cutGraph(g, pm.output_name, {1, channels, 0}, pm.input_name);
    log::debug("model {}: cut at '{}' (raw head, reg_max {}, {} classes)", path.string(), pm.cut_at, pm.reg_max,
               pm.split_classes);
  } else {
    if (g.output_size() != 1) {
      std::string shapes;
      for (const auto& o : g.output()) shapes += (shapes.empty() ? "" : ", ") + o.name() + " " + shapeString(o.type());
      throw InputError("model " + path.string() + " has " + std::to_string(g.output_size()) + " outputs (" + shapes +
                        "); a YOLOv8 detector has one output 1x(4+nc)xN or 1x(64+nc)xN");
    }
    pm.output_name = g.output(0).name();
    // Hint for a model without names: ultralytics' decoded output is Concat(boxes, Sigmoid(cls)).
    for (const auto& node : g.node()) {
      if (node.op_type() == "Concat" && node.output_size() == 1 && node.output(0) == pm.output_name) {
        for (const auto& in : node.input()) {
          for (const auto& p : g.node()) {
            if (p.op_type() == "Sigmoid" && p.output_size() == 1 && p.output(0) == in) {
              pm.output_from_concat_with_sigmoid = true;
            }
          }
        }
      }
    }
  }
  if (const int folded = foldConstantIdentities(g)) {
    log::debug("model {}: {} Identity node(s) of constants folded into initializers", path.string(), folded);
  }
  checkOperators(g, path);
  if (rewrites.fuse_silu) {
    pm.silu_fused = internal::fuseSilu(g);
    log::debug("model {}: {} SiLU (Mul of Sigmoid) pair(s) fused", path.string(), pm.silu_fused);
  }
  if (!model.SerializeToString(&pm.bytes)) {
    throw InputError("model " + path.string() + ": cannot serialise the prepared graph");
  }
  return pm;
}

}  // namespace gapf::detect
