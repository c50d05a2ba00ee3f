#include "trainer/graph/onnx_import.h"

#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <initializer_list>
#include <map>
#include <stdexcept>

#include "trainer/graph/onnx_proto.h"
#include "trainer/graph/protobuf_wire.h"

namespace rapl::graph {
namespace {

using onnx::AttributeProto;
using onnx::NodeProto;
using onnx::TensorProto;

// An activation value: a FloatGraph tensor, or after Flatten/Reshape/Gemm a [N, K] matrix
// whose K elements are the tensor's in ONNX's C, H, W order.
struct Activation {
  std::uint32_t tensor = 0;
  bool flat = false;
};

constexpr std::int64_t kMaxElements = std::int64_t{1} << 31;
constexpr std::int64_t kMaxExtent = 1 << 16;

std::string join(const std::vector<std::int64_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

class Importer {
 public:
  Importer(const onnx::ModelProto& model, std::string source, const OnnxImportOptions& options)
      : m_(model), source_(std::move(source)), options_(options) {}

  FloatGraph run() {
    check_model();
    setup_inputs();
    for (const NodeProto& n : m_.graph.nodes)
      for (const std::string& in : n.inputs)
        if (!in.empty()) ++uses_[in];
    for (const auto& out : m_.graph.outputs) ++uses_[out.name];
    for (index_ = 0; index_ < m_.graph.nodes.size(); ++index_) lower(m_.graph.nodes[index_]);
    node_ = nullptr;
    set_output();
    const std::string problem = validate(g_);
    if (!problem.empty()) fail("imported graph is invalid: " + problem);
    return std::move(g_);
  }

 private:
  // ---- errors -------------------------------------------------------------------------------
  [[noreturn]] void fail(const std::string& msg) const {
    if (node_ == nullptr) throw std::runtime_error(source_ + ": " + msg);
    const std::string who = node_->name.empty() ? "#" + std::to_string(index_) : "'" + node_->name + "'";
    throw std::runtime_error(source_ + ": node " + who + " (" + node_->op_type + "): " + msg);
  }

  // ---- model-level checks -------------------------------------------------------------------
  void check_model() {
    if (!m_.has_graph) fail("not an ONNX model (no ModelProto.graph)");
    const onnx::OpsetId* opset = nullptr;
    for (const auto& o : m_.opsets)
      if (o.domain.empty() || o.domain == "ai.onnx") opset = &o;
    if (opset == nullptr) fail("no opset_import for the default ONNX domain");
    opset_ = opset->version;
    if (opset_ < kOnnxMinOpset || opset_ > kOnnxMaxOpset)
      fail("opset " + std::to_string(opset_) + " unsupported (this importer supports opsets " +
           std::to_string(kOnnxMinOpset) + " to " + std::to_string(kOnnxMaxOpset) + ")");
    if (m_.graph.sparse_initializers > 0) fail("sparse initializers are unsupported");
  }

  void setup_inputs() {
    for (const TensorProto& t : m_.graph.initializers) {
      if (t.name.empty()) fail("an initializer has no name");
      if (!constants_.emplace(t.name, &t).second) fail("initializer '" + t.name + "' defined twice");
    }
    const onnx::ValueInfoProto* image = nullptr;
    std::string names;
    int count = 0;
    for (const auto& in : m_.graph.inputs) {
      if (constants_.count(in.name)) continue;  // IR < 4 lists initializers as inputs too
      names += (count ? ", '" : "'") + in.name + "'";
      ++count;
      image = &in;
    }
    if (count != 1)
      fail("graph has " + std::to_string(count) + " non-initializer inputs (" + names + "); expected one image");
    if (image->elem_type != onnx::kFloat)
      fail("input '" + image->name + "' has element type " + onnx::data_type_name(image->elem_type) +
           ", expected FLOAT");
    if (!image->has_shape || image->dims.size() != 4)
      fail("input '" + image->name + "' must be N x 3 x H x W (its shape has rank " +
           std::to_string(image->dims.size()) + ")");
    const auto& d = image->dims;
    if (!d[1].has_value || d[1].value != 3)
      fail("input '" + image->name + "' must have 3 channels (N x 3 x H x W), it has " +
           (d[1].has_value ? std::to_string(d[1].value) : "'" + d[1].param + "'"));
    auto extent = [&](const onnx::Dimension& dim, std::uint32_t override_value, const char* what) -> std::uint32_t {
      if (override_value > kMaxExtent) fail(std::string("requested input ") + what + " " + std::to_string(override_value) + " is too large");
      if (override_value != 0) return override_value;
      if (!dim.has_value)
        fail("input '" + image->name + "' has a symbolic " + what + " ('" + dim.param +
             "'); give it in OnnxImportOptions (input_h, input_w)");
      if (dim.value <= 0 || dim.value > kMaxExtent)
        fail("input '" + image->name + "' has " + what + " " + std::to_string(dim.value));
      return static_cast<std::uint32_t>(dim.value);
    };
    const std::uint32_t h = extent(d[2], options_.input_h, "height");
    const std::uint32_t w = extent(d[3], options_.input_w, "width");
    g_.input = add_tensor(image->name, h, w, 3, -1);
    acts_[image->name] = {g_.input, false};
    g_.preprocess = options_.preprocess.value_or(imagenet_preprocess());
  }

  void set_output() {
    if (m_.graph.outputs.size() != 1)
      fail("graph has " + std::to_string(m_.graph.outputs.size()) + " outputs; expected one (the features)");
    const auto& out = m_.graph.outputs[0];
    auto it = acts_.find(out.name);
    if (it == acts_.end()) fail("graph output '" + out.name + "' is not computed by any node");
    Tensor& t = g_.tensors[it->second.tensor];
    if (t.h * t.w != 1)
      fail("graph output '" + out.name + "' is a " + std::to_string(t.c) + " x " + std::to_string(t.h) + " x " +
           std::to_string(t.w) + " map; only feature vectors (after GlobalAveragePool or Gemm) are supported");
    if (options_.input_h == 0 && options_.input_w == 0 && out.has_shape && !out.dims.empty()) {
      const auto& last = out.dims.back();
      std::int64_t declared = 1;
      bool known = true;
      for (std::size_t i = 1; i < out.dims.size(); ++i) {
        known = known && out.dims[i].has_value;
        declared *= out.dims[i].has_value ? out.dims[i].value : 1;
      }
      if (known && out.dims.size() >= 2 && declared != static_cast<std::int64_t>(t.c))
        fail("graph output '" + out.name + "' is declared with " + std::to_string(declared) + " (" +
             std::to_string(last.value) + " last) features per image, the nodes compute " + std::to_string(t.c));
    }
    t.name = out.name;
    g_.output = it->second.tensor;
  }

  // ---- values -------------------------------------------------------------------------------
  std::uint32_t add_tensor(const std::string& name, std::uint32_t h, std::uint32_t w, std::uint32_t c, int producer) {
    const std::uint32_t id = g_.add_tensor(name, h, w, c);
    producer_.push_back(producer);
    return id;
  }

  const Activation& act(const std::string& name) {
    auto it = acts_.find(name);
    if (it != acts_.end()) return it->second;
    if (constants_.count(name)) fail("input '" + name + "' is a constant where an activation is expected");
    fail("input '" + name + "' is not produced by an earlier node nor a graph input");
  }
  bool is_constant(const std::string& name) const { return constants_.count(name) > 0; }
  const TensorProto& constant(const std::string& name) {
    auto it = constants_.find(name);
    if (it != constants_.end()) return *it->second;
    if (acts_.count(name)) fail("input '" + name + "' is computed at run time; only constant (initializer) weights are supported");
    fail("input '" + name + "' is not an initializer nor the output of an earlier Constant node");
  }
  void define(const std::string& name, const Activation& a) {
    if (acts_.count(name) || constants_.count(name)) fail("output '" + name + "' is defined twice");
    acts_[name] = a;
  }
  void define_constant(const std::string& name, const TensorProto* t) {
    if (acts_.count(name) || constants_.count(name)) fail("output '" + name + "' is defined twice");
    constants_[name] = t;
  }

  std::int64_t numel(const TensorProto& t) {
    std::int64_t n = 1;
    for (std::int64_t d : t.dims) {
      if (d < 0 || d > kMaxElements) fail("tensor '" + t.name + "' has dimension " + std::to_string(d));
      n *= d;
      if (n > kMaxElements) fail("tensor '" + t.name + "' has more than 2^31 elements");
    }
    return n;
  }

  std::vector<float> floats(const TensorProto& t) {
    const std::int64_t n = numel(t);
    const auto count = static_cast<std::size_t>(n);
    if (t.external) fail("tensor '" + t.name + "' keeps its data in an external file (unsupported; re-export with the weights inside)");
    if (t.segmented) fail("tensor '" + t.name + "' is segmented (unsupported)");
    std::vector<float> out;
    if (t.data_type == onnx::kFloat) {
      if (t.has_raw_data) {
        if (t.raw_data.size() != count * 4)
          fail("tensor '" + t.name + "' " + join(t.dims) + " has " + std::to_string(t.raw_data.size()) +
               " bytes of raw data, expected " + std::to_string(count * 4));
        out.resize(count);
        if (count) std::memcpy(out.data(), t.raw_data.data(), count * 4);
      } else {
        if (t.float_data.size() != count)
          fail("tensor '" + t.name + "' " + join(t.dims) + " has " + std::to_string(t.float_data.size()) +
               " float values, expected " + std::to_string(count));
        out = t.float_data;
      }
    } else if (t.data_type == onnx::kDouble) {
      if (t.has_raw_data) {
        if (t.raw_data.size() != count * 8)
          fail("tensor '" + t.name + "' has " + std::to_string(t.raw_data.size()) + " bytes of raw data, expected " +
               std::to_string(count * 8));
        out.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
          double v;
          std::memcpy(&v, t.raw_data.data() + 8 * i, 8);
          out[i] = static_cast<float>(v);
        }
      } else {
        if (t.double_data.size() != count) fail("tensor '" + t.name + "' has the wrong number of double values");
        out.assign(t.double_data.begin(), t.double_data.end());
      }
    } else {
      fail("tensor '" + t.name + "' has element type " + onnx::data_type_name(t.data_type) +
           ", expected FLOAT (or DOUBLE)");
    }
    for (float v : out)
      if (!std::isfinite(v)) fail("tensor '" + t.name + "' holds a non-finite value");
    return out;
  }

  std::vector<std::int64_t> ints(const TensorProto& t) {
    const auto count = static_cast<std::size_t>(numel(t));
    if (t.external) fail("tensor '" + t.name + "' keeps its data in an external file (unsupported)");
    std::vector<std::int64_t> out;
    if (t.data_type != onnx::kInt64 && t.data_type != onnx::kInt32)
      fail("tensor '" + t.name + "' has element type " + onnx::data_type_name(t.data_type) + ", expected INT64");
    const std::size_t width = t.data_type == onnx::kInt64 ? 8 : 4;
    if (t.has_raw_data) {
      if (t.raw_data.size() != count * width) fail("tensor '" + t.name + "' has the wrong raw data size");
      out.resize(count);
      for (std::size_t i = 0; i < count; ++i) {
        if (width == 8) {
          std::memcpy(&out[i], t.raw_data.data() + 8 * i, 8);
        } else {
          std::int32_t v;
          std::memcpy(&v, t.raw_data.data() + 4 * i, 4);
          out[i] = v;
        }
      }
    } else {
      if (t.int64_data.size() != count) fail("tensor '" + t.name + "' has the wrong number of integer values");
      out = t.int64_data;
    }
    return out;
  }

  // ---- attributes ---------------------------------------------------------------------------
  void allow_attributes(const NodeProto& n, std::initializer_list<const char*> names) {
    for (const AttributeProto& a : n.attributes) {
      bool known = false;
      for (const char* name : names) known = known || a.name == name;
      if (!known) fail("attribute '" + a.name + "' unsupported");
      if (!a.ref_attr_name.empty()) fail("attribute '" + a.name + "' refers to a function attribute (unsupported)");
    }
  }
  const AttributeProto* find(const NodeProto& n, const char* name) {
    const AttributeProto* found = nullptr;
    for (const AttributeProto& a : n.attributes)
      if (a.name == name) {
        if (found) fail(std::string("attribute '") + name + "' given twice");
        found = &a;
      }
    return found;
  }
  std::int64_t attr_int(const NodeProto& n, const char* name, std::int64_t fallback) {
    const AttributeProto* a = find(n, name);
    if (!a) return fallback;
    if ((a->type != 0 && a->type != onnx::kAttrInt) || (a->type == 0 && !a->has_i))
      fail(std::string("attribute '") + name + "' is not an integer");
    return a->i;
  }
  float attr_float(const NodeProto& n, const char* name, float fallback) {
    const AttributeProto* a = find(n, name);
    if (!a) return fallback;
    if ((a->type != 0 && a->type != onnx::kAttrFloat) || (a->type == 0 && !a->has_f))
      fail(std::string("attribute '") + name + "' is not a float");
    return a->f;
  }
  std::string attr_string(const NodeProto& n, const char* name, const std::string& fallback) {
    const AttributeProto* a = find(n, name);
    if (!a) return fallback;
    if ((a->type != 0 && a->type != onnx::kAttrString) || (a->type == 0 && !a->has_s))
      fail(std::string("attribute '") + name + "' is not a string");
    return a->s;
  }
  std::vector<std::int64_t> attr_ints(const NodeProto& n, const char* name, std::vector<std::int64_t> fallback) {
    const AttributeProto* a = find(n, name);
    if (!a) return fallback;
    if (a->type != 0 && a->type != onnx::kAttrInts) fail(std::string("attribute '") + name + "' is not a list of integers");
    return a->ints;
  }

  void need_inputs(const NodeProto& n, std::size_t lo, std::size_t hi) {
    std::size_t given = n.inputs.size();
    while (given > 0 && n.inputs[given - 1].empty()) --given;  // trailing optional inputs left out
    if (given < lo || given > hi)
      fail("has " + std::to_string(given) + " inputs, expected " +
           (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)));
    for (std::size_t i = 0; i < lo; ++i)
      if (n.inputs[i].empty()) fail("required input " + std::to_string(i) + " is empty");
  }
  // The first output; any further (optional) outputs must be unused.
  const std::string& single_output(const NodeProto& n) {
    if (n.outputs.empty() || n.outputs[0].empty()) fail("has no output");
    for (std::size_t i = 1; i < n.outputs.size(); ++i)
      if (!n.outputs[i].empty() && uses_[n.outputs[i]] > 0)
        fail("output " + std::to_string(i) + " ('" + n.outputs[i] + "') is used; only the first output is supported");
    return n.outputs[0];
  }

  // The op that wrote an activation and may still be changed (BatchNorm folding, ReLU/bias
  // fusion): only if `name` is its sole reader's input. @return nullptr if none.
  Op* fusable_producer(const std::string& name, const Activation& a) {
    const int p = producer_[a.tensor];
    if (p < 0 || uses_[name] != 1) return nullptr;
    return &g_.ops[static_cast<std::size_t>(p)];
  }
  std::string origin(const std::string& name, const Activation& a) {
    const int p = producer_[a.tensor];
    if (p < 0) return "'" + name + "' is the graph input";
    const Op& op = g_.ops[static_cast<std::size_t>(p)];
    std::string s = "'" + name + "' comes from " + to_string(op.kind) + " '" + op.name + "'";
    if (uses_[name] != 1) s += " and has " + std::to_string(uses_[name]) + " readers";
    else if (op.relu) s += " after a ReLU";
    return s;
  }

  // ---- ops ----------------------------------------------------------------------------------
  void lower(const NodeProto& n) {
    node_ = &n;
    if (!n.domain.empty() && n.domain != "ai.onnx") fail("ops of domain '" + n.domain + "' are unsupported");
    const std::string& op = n.op_type;
    if (op == "Conv") conv(n);
    else if (op == "BatchNormalization") batch_norm(n);
    else if (op == "Relu") relu(n);
    else if (op == "MaxPool") max_pool(n);
    else if (op == "Add") add(n);
    else if (op == "GlobalAveragePool") global_average_pool(n);
    else if (op == "Flatten") flatten(n);
    else if (op == "Reshape") reshape(n);
    else if (op == "Gemm") gemm(n);
    else if (op == "Identity") identity(n);
    else if (op == "Constant") constant_node(n);
    else
      fail("unsupported op (supported: Conv, BatchNormalization, Relu, MaxPool, Add, GlobalAveragePool, Flatten, "
           "Reshape, Gemm, Identity, Constant)");
  }

  const Activation& image_input(const NodeProto& n) {
    const Activation& x = act(n.inputs[0]);
    if (x.flat) fail("input '" + n.inputs[0] + "' is a flattened matrix, expected an N x C x H x W image");
    return x;
  }

  // Kernel, strides, pads and auto_pad of Conv / MaxPool -> Window; checks dilations.
  Window window(const NodeProto& n, const Tensor& in, std::int64_t kh, std::int64_t kw) {
    for (std::int64_t d : attr_ints(n, "dilations", {1, 1}))
      if (d != 1) fail("dilations " + join(attr_ints(n, "dilations", {})) + " unsupported (only 1)");
    const auto strides = attr_ints(n, "strides", {1, 1});
    if (strides.size() != 2 || strides[0] < 1 || strides[1] < 1 || strides[0] > kMaxExtent || strides[1] > kMaxExtent)
      fail("strides " + join(strides) + " unsupported (two positive values)");
    if (kh < 1 || kw < 1 || kh > kMaxExtent || kw > kMaxExtent)
      fail("kernel " + std::to_string(kh) + "x" + std::to_string(kw) + " unsupported");
    Window w;
    w.kernel_h = static_cast<std::uint32_t>(kh);
    w.kernel_w = static_cast<std::uint32_t>(kw);
    w.stride_h = static_cast<std::uint32_t>(strides[0]);
    w.stride_w = static_cast<std::uint32_t>(strides[1]);
    const std::string auto_pad = attr_string(n, "auto_pad", "NOTSET");
    if (auto_pad == "NOTSET") {
      const auto pads = attr_ints(n, "pads", {0, 0, 0, 0});
      if (pads.size() != 4) fail("pads " + join(pads) + " unsupported (four values for 2-D)");
      for (std::int64_t p : pads)
        if (p < 0 || p > kMaxExtent) fail("pads " + join(pads) + " unsupported");
      w.pad_top = static_cast<std::uint32_t>(pads[0]);
      w.pad_left = static_cast<std::uint32_t>(pads[1]);
      w.pad_bottom = static_cast<std::uint32_t>(pads[2]);
      w.pad_right = static_cast<std::uint32_t>(pads[3]);
    } else if (auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER") {
      if (find(n, "pads")) fail("both auto_pad and pads given");
      auto same = [&](std::uint32_t in_size, std::uint32_t k, std::uint32_t s, std::uint32_t* a, std::uint32_t* b) {
        const std::int64_t out = (std::int64_t{in_size} + s - 1) / s;
        const std::int64_t total = std::max<std::int64_t>((out - 1) * s + k - in_size, 0);
        const std::int64_t small = total / 2, large = total - small;
        *a = static_cast<std::uint32_t>(auto_pad == "SAME_UPPER" ? small : large);
        *b = static_cast<std::uint32_t>(auto_pad == "SAME_UPPER" ? large : small);
      };
      same(in.h, w.kernel_h, w.stride_h, &w.pad_top, &w.pad_bottom);
      same(in.w, w.kernel_w, w.stride_w, &w.pad_left, &w.pad_right);
    } else if (auto_pad != "VALID") {
      fail("auto_pad '" + auto_pad + "' unsupported");
    }
    if (w.pad_top >= w.kernel_h || w.pad_bottom >= w.kernel_h || w.pad_left >= w.kernel_w || w.pad_right >= w.kernel_w)
      fail("padding not smaller than the kernel is unsupported");
    return w;
  }

  std::uint32_t window_output(const Tensor& in, const Window& w, std::uint32_t c) {
    const std::uint32_t oh = artifact::window_output_size(in.h, w.pad_top, w.pad_bottom, w.kernel_h, w.stride_h);
    const std::uint32_t ow = artifact::window_output_size(in.w, w.pad_left, w.pad_right, w.kernel_w, w.stride_w);
    if (oh == 0 || ow == 0)
      fail("kernel " + std::to_string(w.kernel_h) + "x" + std::to_string(w.kernel_w) + " does not fit the " +
           std::to_string(in.h) + "x" + std::to_string(in.w) + " input");
    return add_tensor(single_output(*node_), oh, ow, c, static_cast<int>(g_.ops.size()));
  }

  void conv(const NodeProto& n) {
    allow_attributes(n, {"auto_pad", "dilations", "group", "kernel_shape", "pads", "strides"});
    need_inputs(n, 2, 3);
    const Activation x = image_input(n);
    const Tensor in = g_.tensors[x.tensor];
    const TensorProto& wt = constant(n.inputs[1]);
    if (attr_int(n, "group", 1) != 1)
      fail("group=" + std::to_string(attr_int(n, "group", 1)) + " unsupported (no grouped or depthwise convolution)");
    if (wt.dims.size() != 4) fail("weight '" + wt.name + "' has shape " + join(wt.dims) + "; only 2-D convolution is supported");
    const std::int64_t cout = wt.dims[0], cin = wt.dims[1], kh = wt.dims[2], kw = wt.dims[3];
    if (cin != in.c)
      fail("weight '" + wt.name + "' " + join(wt.dims) + " expects " + std::to_string(cin) + " input channels, input '" +
           n.inputs[0] + "' has " + std::to_string(in.c));
    if (cout < 1 || cout > kMaxExtent) fail("weight '" + wt.name + "' has " + std::to_string(cout) + " output channels");
    const auto kernel_shape = attr_ints(n, "kernel_shape", {kh, kw});
    if (kernel_shape != std::vector<std::int64_t>{kh, kw})
      fail("kernel_shape " + join(kernel_shape) + " differs from the weight's " + join(wt.dims));
    Op op;
    op.kind = OpKind::kConv2D;
    op.name = n.name;
    op.input0 = x.tensor;
    op.window = window(n, in, kh, kw);
    const std::vector<float> w = floats(wt);
    op.weights.resize(w.size());
    // [Cout][Cin][kh][kw] -> [Cout][kh][kw][Cin]
    for (std::int64_t o = 0; o < cout; ++o)
      for (std::int64_t i = 0; i < cin; ++i)
        for (std::int64_t y = 0; y < kh; ++y)
          for (std::int64_t z = 0; z < kw; ++z)
            op.weights[static_cast<std::size_t>(((o * kh + y) * kw + z) * cin + i)] =
                w[static_cast<std::size_t>(((o * cin + i) * kh + y) * kw + z)];
    if (n.inputs.size() > 2 && !n.inputs[2].empty()) {
      op.bias = floats(constant(n.inputs[2]));
      if (op.bias.size() != static_cast<std::size_t>(cout))
        fail("bias '" + n.inputs[2] + "' has " + std::to_string(op.bias.size()) + " values, expected " + std::to_string(cout));
    } else {
      op.bias.assign(static_cast<std::size_t>(cout), 0.0f);
    }
    op.output = window_output(in, op.window, static_cast<std::uint32_t>(cout));
    g_.ops.push_back(std::move(op));
    define(n.outputs[0], {g_.ops.back().output, false});
  }

  void batch_norm(const NodeProto& n) {
    allow_attributes(n, {"epsilon", "momentum", "spatial", "training_mode"});
    need_inputs(n, 5, 5);
    const std::string& out = single_output(n);
    if (attr_int(n, "training_mode", 0) != 0) fail("training_mode=1 unsupported (export the model in eval mode)");
    if (attr_int(n, "spatial", 1) != 1) fail("spatial=0 unsupported");
    const double eps = attr_float(n, "epsilon", 1e-5f);
    const Activation x = image_input(n);
    Op* conv = fusable_producer(n.inputs[0], x);
    if (conv == nullptr || conv->kind != OpKind::kConv2D || conv->relu)
      fail("BatchNormalization is only supported right after a Conv that nothing else reads; input " +
           origin(n.inputs[0], x));
    const std::size_t c = g_.tensors[x.tensor].c;
    const std::vector<float> gamma = floats(constant(n.inputs[1])), beta = floats(constant(n.inputs[2])),
                             mean = floats(constant(n.inputs[3])), var = floats(constant(n.inputs[4]));
    if (gamma.size() != c || beta.size() != c || mean.size() != c || var.size() != c)
      fail("scale/bias/mean/var must have " + std::to_string(c) + " values each");
    const std::size_t per_channel = conv->weights.size() / c;
    for (std::size_t o = 0; o < c; ++o) {
      if (var[o] + eps <= 0) fail("variance + epsilon of channel " + std::to_string(o) + " is not positive");
      const double s = gamma[o] / std::sqrt(static_cast<double>(var[o]) + eps);
      for (std::size_t i = 0; i < per_channel; ++i) {
        float& wv = conv->weights[o * per_channel + i];
        wv = static_cast<float>(wv * s);
      }
      conv->bias[o] = static_cast<float>((conv->bias[o] - mean[o]) * s + beta[o]);
    }
    define(out, x);
  }

  void relu(const NodeProto& n) {
    allow_attributes(n, {});
    need_inputs(n, 1, 1);
    const Activation x = act(n.inputs[0]);
    const int p = producer_[x.tensor];
    if (p >= 0 && g_.ops[static_cast<std::size_t>(p)].relu) {  // ReLU of a ReLU: nothing to do
      define(single_output(n), x);
      return;
    }
    Op* op = fusable_producer(n.inputs[0], x);
    if (op == nullptr || op->kind == OpKind::kMaxPool2D || op->kind == OpKind::kGlobalAvgPool)
      fail("Relu is only supported fused into the Conv, Add or Gemm before it; input " + origin(n.inputs[0], x));
    op->relu = true;
    define(single_output(n), x);
  }

  void max_pool(const NodeProto& n) {
    allow_attributes(n, {"auto_pad", "ceil_mode", "dilations", "kernel_shape", "pads", "storage_order", "strides"});
    need_inputs(n, 1, 1);
    if (attr_int(n, "ceil_mode", 0) != 0) fail("ceil_mode=1 unsupported");
    const auto k = attr_ints(n, "kernel_shape", {});
    if (k.size() != 2) fail("kernel_shape " + join(k) + " unsupported (two values for 2-D)");
    const Activation x = image_input(n);
    const Tensor in = g_.tensors[x.tensor];
    Op op;
    op.kind = OpKind::kMaxPool2D;
    op.name = n.name;
    op.input0 = x.tensor;
    op.window = window(n, in, k[0], k[1]);
    op.output = window_output(in, op.window, in.c);
    g_.ops.push_back(std::move(op));
    define(n.outputs[0], {g_.ops.back().output, false});
  }

  void add(const NodeProto& n) {
    allow_attributes(n, {});
    need_inputs(n, 2, 2);
    const std::string& out = single_output(n);
    const bool ca = is_constant(n.inputs[0]), cb = is_constant(n.inputs[1]);
    if (ca && cb) fail("Add of two constants is unsupported");
    if (ca || cb) {  // a bias: fold into the Conv / Gemm before
      const std::string& name = ca ? n.inputs[1] : n.inputs[0];
      const TensorProto& k = constant(ca ? n.inputs[0] : n.inputs[1]);
      const Activation x = act(name);
      Op* op = fusable_producer(name, x);
      if (op == nullptr || op->relu || (op->kind != OpKind::kConv2D && op->kind != OpKind::kFullyConnected))
        fail("Add of a constant is only supported as a bias right after a Conv or Gemm; input " + origin(name, x));
      const std::vector<float> v = floats(k);
      const std::size_t c = g_.tensors[x.tensor].c;
      const auto& d = k.dims;
      bool ok = v.size() == 1;
      if (v.size() == c && c > 1) {
        if (x.flat) ok = d.size() <= 2 && d.back() == static_cast<std::int64_t>(c);
        else ok = (d.size() == 3 || d.size() == 4) && d[d.size() - 3] == static_cast<std::int64_t>(c) &&
                  d[d.size() - 2] == 1 && d.back() == 1 && (d.size() == 3 || d[0] == 1);
      }
      if (!ok) fail("constant '" + k.name + "' " + join(d) + " does not broadcast per channel over " + std::to_string(c) + " channels");
      for (std::size_t i = 0; i < c; ++i) op->bias[i] += v.size() == 1 ? v[0] : v[i];
      define(out, x);
      return;
    }
    const Activation a = act(n.inputs[0]), b = act(n.inputs[1]);
    const Tensor ta = g_.tensors[a.tensor], tb = g_.tensors[b.tensor];
    if (a.flat != b.flat || ta.h != tb.h || ta.w != tb.w || ta.c != tb.c)
      fail("inputs '" + n.inputs[0] + "' and '" + n.inputs[1] + "' differ in shape (broadcasting is unsupported)");
    Op op;
    op.kind = OpKind::kAdd;
    op.name = n.name;
    op.input0 = a.tensor;
    op.input1 = b.tensor;
    op.output = add_tensor(out, ta.h, ta.w, ta.c, static_cast<int>(g_.ops.size()));
    g_.ops.push_back(std::move(op));
    define(out, {g_.ops.back().output, a.flat});
  }

  void global_average_pool(const NodeProto& n) {
    allow_attributes(n, {});
    need_inputs(n, 1, 1);
    const Activation x = image_input(n);
    Op op;
    op.kind = OpKind::kGlobalAvgPool;
    op.name = n.name;
    op.input0 = x.tensor;
    op.output = add_tensor(single_output(n), 1, 1, g_.tensors[x.tensor].c, static_cast<int>(g_.ops.size()));
    g_.ops.push_back(std::move(op));
    define(n.outputs[0], {g_.ops.back().output, false});
  }

  void flatten(const NodeProto& n) {
    allow_attributes(n, {"axis"});
    need_inputs(n, 1, 1);
    const Activation x = act(n.inputs[0]);
    const std::int64_t rank = x.flat ? 2 : 4;
    std::int64_t axis = attr_int(n, "axis", 1);
    if (axis < 0) axis += rank;
    if (axis != 1) fail("axis=" + std::to_string(attr_int(n, "axis", 1)) + " unsupported (only 1: one row per image)");
    define(single_output(n), {x.tensor, true});
  }

  void reshape(const NodeProto& n) {
    allow_attributes(n, {"allowzero"});
    need_inputs(n, 2, 2);
    const Activation x = act(n.inputs[0]);
    const std::vector<std::int64_t> s = ints(constant(n.inputs[1]));
    const bool allowzero = attr_int(n, "allowzero", 0) != 0;
    const auto k = static_cast<std::int64_t>(g_.tensors[x.tensor].elements());
    const bool first_is_n = s.size() == 2 && (s[0] == 1 || (s[0] == 0 && !allowzero));
    const bool ok = s.size() == 2 && ((first_is_n && (s[1] == k || s[1] == -1)) || (s[0] == -1 && s[1] == k));
    if (!ok) fail("Reshape to " + join(s) + " unsupported (only flattening to [N, " + std::to_string(k) + "])");
    define(single_output(n), {x.tensor, true});
  }

  void gemm(const NodeProto& n) {
    allow_attributes(n, {"alpha", "beta", "transA", "transB"});
    need_inputs(n, 2, 3);
    const Activation x = act(n.inputs[0]);
    if (!x.flat) fail("input '" + n.inputs[0] + "' is not a matrix (Flatten it first)");
    if (attr_int(n, "transA", 0) != 0) fail("transA=1 unsupported");
    const bool trans_b = attr_int(n, "transB", 0) != 0;
    const float alpha = attr_float(n, "alpha", 1.0f), beta = attr_float(n, "beta", 1.0f);
    const Tensor in = g_.tensors[x.tensor];
    const TensorProto& bt = constant(n.inputs[1]);
    const auto k = static_cast<std::int64_t>(in.elements());
    if (bt.dims.size() != 2 || bt.dims[trans_b ? 1 : 0] != k)
      fail("weight '" + bt.name + "' " + join(bt.dims) + " does not match " + std::to_string(k) + " input features" +
           (trans_b ? " (transB=1)" : " (transB=0)"));
    const std::int64_t cout = bt.dims[trans_b ? 0 : 1];
    if (cout < 1 || cout > kMaxElements / std::max<std::int64_t>(k, 1)) fail("weight '" + bt.name + "' has a bad shape");
    const std::vector<float> b = floats(bt);
    Op op;
    op.kind = OpKind::kFullyConnected;
    op.name = n.name;
    op.input0 = x.tensor;
    op.weights.resize(b.size());
    // Our input order is H, W, C; ONNX's flattened order is C, H, W.
    const std::int64_t hw = std::int64_t{in.h} * in.w, c = in.c;
    for (std::int64_t o = 0; o < cout; ++o)
      for (std::int64_t j = 0; j < k; ++j) {
        const std::int64_t ours = (j % hw) * c + j / hw;  // j = ch * hw + pixel
        const float v = trans_b ? b[static_cast<std::size_t>(o * k + j)] : b[static_cast<std::size_t>(j * cout + o)];
        op.weights[static_cast<std::size_t>(o * k + ours)] = alpha * v;
      }
    op.bias.assign(static_cast<std::size_t>(cout), 0.0f);
    if (n.inputs.size() > 2 && !n.inputs[2].empty()) {
      const TensorProto& ct = constant(n.inputs[2]);
      const std::vector<float> v = floats(ct);
      const bool row = v.size() == static_cast<std::size_t>(cout) && !ct.dims.empty() && ct.dims.back() == cout &&
                       (ct.dims.size() == 1 || (ct.dims.size() == 2 && ct.dims[0] == 1));
      if (v.size() != 1 && !row) fail("bias '" + ct.name + "' " + join(ct.dims) + " does not broadcast to [N, " + std::to_string(cout) + "]");
      for (std::size_t i = 0; i < op.bias.size(); ++i) op.bias[i] = beta * (v.size() == 1 ? v[0] : v[i]);
    }
    op.output = add_tensor(single_output(n), 1, 1, static_cast<std::uint32_t>(cout), static_cast<int>(g_.ops.size()));
    g_.ops.push_back(std::move(op));
    define(n.outputs[0], {g_.ops.back().output, true});
  }

  void identity(const NodeProto& n) {
    allow_attributes(n, {});
    need_inputs(n, 1, 1);
    const std::string& out = single_output(n);
    if (is_constant(n.inputs[0])) define_constant(out, &constant(n.inputs[0]));
    else define(out, act(n.inputs[0]));
  }

  void constant_node(const NodeProto& n) {
    allow_attributes(n, {"value", "value_float", "value_floats", "value_int", "value_ints"});
    if (n.attributes.size() != 1) fail("needs exactly one of value, value_float(s), value_int(s)");
    const AttributeProto& a = n.attributes[0];
    const std::string& out = single_output(n);
    TensorProto t;
    if (a.name == "value") {
      if (a.t.size() != 1) fail("attribute 'value' holds no tensor");
      t = a.t[0];
    } else if (a.name == "value_float") {
      t.data_type = onnx::kFloat;
      t.float_data = {a.f};
    } else if (a.name == "value_floats") {
      t.data_type = onnx::kFloat;
      t.dims = {static_cast<std::int64_t>(a.floats.size())};
      t.float_data = a.floats;
    } else if (a.name == "value_int") {
      t.data_type = onnx::kInt64;
      t.int64_data = {a.i};
    } else {
      t.data_type = onnx::kInt64;
      t.dims = {static_cast<std::int64_t>(a.ints.size())};
      t.int64_data = a.ints;
    }
    t.name = out;
    owned_.push_back(std::move(t));
    define_constant(out, &owned_.back());
  }

  const onnx::ModelProto& m_;
  std::string source_;
  OnnxImportOptions options_;
  std::int64_t opset_ = 0;
  FloatGraph g_;
  std::map<std::string, const TensorProto*> constants_;
  std::deque<TensorProto> owned_;  // tensors of Constant nodes (stable addresses)
  std::map<std::string, Activation> acts_;
  std::map<std::string, int> uses_;  // readers of each value (node inputs and graph outputs)
  std::vector<int> producer_;        // per tensor: the op index that writes it, -1 for the input
  const NodeProto* node_ = nullptr;
  std::size_t index_ = 0;
};

}  // namespace

Preprocess imagenet_preprocess() {
  Preprocess p;
  p.rgb = true;
  p.pixel_scale = 1.0f / 255.0f;
  const float mean[3] = {0.485f, 0.456f, 0.406f}, stddev[3] = {0.229f, 0.224f, 0.225f};
  for (int c = 0; c < 3; ++c) {
    p.mean[c] = mean[c];
    p.stddev[c] = stddev[c];
  }
  return p;
}

FloatGraph import_onnx_bytes(std::string_view bytes, const std::string& source, const OnnxImportOptions& options) {
  onnx::ModelProto model;
  try {
    model = onnx::parse_model(bytes);
  } catch (const pb::ParseError& e) {
    throw std::runtime_error(source + ": not a valid ONNX file (corrupt or truncated): " + e.what());
  }
  return Importer(model, source, options).run();
}

FloatGraph import_onnx(const std::filesystem::path& file, const OnnxImportOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw std::runtime_error(file.string() + ": no such file");
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error(file.string() + ": cannot read");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), size)) throw std::runtime_error(file.string() + ": read error");
  return import_onnx_bytes(bytes, file.string(), options);
}

}  // namespace rapl::graph
