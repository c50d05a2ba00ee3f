#include "trainer/graph/from_backbone.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "trainer/graph/graph_backbone.h"
#include "trainer/learn/backbone.h"

namespace rapl::graph {
namespace {

class Builder {
 public:
  explicit Builder(learn::Backbone& b)
      : topology_(b.topology()), grid_(static_cast<std::uint32_t>(b.readout_grid())), tensors_(learn::named_tensors(b)) {
    for (const auto& m : b.named_modules("", false))
      if (const auto* bn = m.value()->as<torch::nn::BatchNorm2d>()) eps_[m.key()] = bn->options.eps();
  }

  FloatGraph build(std::uint32_t h, std::uint32_t w) {
    torch::NoGradGuard no_grad;
    g_.preprocess = Preprocess{};  // RGB, 1/255, mean 0, stddev 1: trainer backbones' input
    std::uint32_t x = g_.input = g_.add_tensor("input", h, w, 3);
    const auto k = static_cast<std::uint32_t>(get("conv1.weight").size(2));
    x = conv_bn("conv1", "bn1", x, 2, k / 2, true);
    x = max_pool("maxpool", x, 3, 2, 1);
    for (int layer = 1; has("layer" + std::to_string(layer) + ".0.conv1.weight"); ++layer) {
      for (int block = 0;; ++block) {
        const std::string p = "layer" + std::to_string(layer) + "." + std::to_string(block) + ".";
        if (!has(p + "conv1.weight")) break;
        const std::uint32_t stride = layer > 1 && block == 0 ? 2 : 1;
        std::uint32_t y = conv_bn(p + "conv1", p + "bn1", x, stride, 1, true);
        y = conv_bn(p + "conv2", p + "bn2", y, 1, 1, false);
        const std::uint32_t skip =
            has(p + "downsample.0.weight") ? conv_bn(p + "downsample.0", p + "downsample.1", x, stride, 0, false) : x;
        x = add(p + "add", y, skip);
      }
    }
    g_.output = grid_ == 1 ? global_avg_pool(x) : grid_avg_pool(x);
    const std::string problem = validate(g_);
    if (!problem.empty()) throw std::invalid_argument("to_float_graph(" + topology_ + "): " + problem);
    return std::move(g_);
  }

 private:
  bool has(const std::string& name) const { return tensors_.count(name) > 0; }
  torch::Tensor get(const std::string& name) const {
    auto it = tensors_.find(name);
    if (it == tensors_.end()) throw std::invalid_argument("to_float_graph(" + topology_ + "): no tensor '" + name + "'");
    return it->second.detach().to(torch::kCPU, torch::kFloat64);
  }

  static std::vector<float> to_vector(const torch::Tensor& t) {
    const torch::Tensor c = t.to(torch::kFloat32).contiguous();
    return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }

  std::uint32_t conv_bn(const std::string& conv, const std::string& bn, std::uint32_t in, std::uint32_t stride,
                        std::uint32_t pad, bool relu) {
    torch::Tensor w = get(conv + ".weight");  // [Cout][Cin][kh][kw]
    if (w.dim() != 4 || w.size(1) != g_.tensors[in].c)
      throw std::invalid_argument("to_float_graph(" + topology_ + "): '" + conv + ".weight' has shape " +
                                  c10::str(w.sizes()) + ", input has " + std::to_string(g_.tensors[in].c) + " channels");
    const auto cout = static_cast<std::uint32_t>(w.size(0));
    torch::Tensor b = has(conv + ".bias") ? get(conv + ".bias") : torch::zeros({w.size(0)}, torch::kFloat64);
    auto eps_it = eps_.find(bn);
    const double eps = eps_it == eps_.end() ? 1e-5 : eps_it->second;
    const torch::Tensor scale = get(bn + ".weight") / (get(bn + ".running_var") + eps).sqrt();
    w = w * scale.view({-1, 1, 1, 1});
    b = (b - get(bn + ".running_mean")) * scale + get(bn + ".bias");
    Op op;
    op.kind = OpKind::kConv2D;
    op.name = conv;
    op.input0 = in;
    op.relu = relu;
    const auto k_h = static_cast<std::uint32_t>(w.size(2)), k_w = static_cast<std::uint32_t>(w.size(3));
    op.window = {k_h, k_w, stride, stride, pad, pad, pad, pad};
    op.weights = to_vector(w.permute({0, 2, 3, 1}));
    op.bias = to_vector(b);
    const Tensor& ti = g_.tensors[in];
    op.output = g_.add_tensor(conv, artifact::window_output_size(ti.h, pad, pad, k_h, stride),
                              artifact::window_output_size(ti.w, pad, pad, k_w, stride), cout);
    g_.ops.push_back(std::move(op));
    return g_.ops.back().output;
  }

  std::uint32_t max_pool(const std::string& name, std::uint32_t in, std::uint32_t k, std::uint32_t s, std::uint32_t p) {
    Op op;
    op.kind = OpKind::kMaxPool2D;
    op.name = name;
    op.input0 = in;
    op.window = {k, k, s, s, p, p, p, p};
    const Tensor ti = g_.tensors[in];
    op.output = g_.add_tensor(name, artifact::window_output_size(ti.h, p, p, k, s),
                              artifact::window_output_size(ti.w, p, p, k, s), ti.c);
    g_.ops.push_back(std::move(op));
    return g_.ops.back().output;
  }

  std::uint32_t global_avg_pool(std::uint32_t in) {
    Op op;
    op.kind = OpKind::kGlobalAvgPool;
    op.name = "avgpool";
    op.input0 = in;
    op.output = g_.add_tensor("features", 1, 1, g_.tensors[in].c);
    g_.ops.push_back(std::move(op));
    return g_.ops.back().output;
  }

  // The grid readout (grid x grid average pools, cell-major features) as a convolution with
  // kernel = stride = the cell size and weight 1 / cell area from each channel to itself only:
  // the int8 runtime runs it with its convolution kernels (the weight quantizes exactly to
  // 127 steps), and its NHWC output is the trainer's feature order (backbone.cc).
  std::uint32_t grid_avg_pool(std::uint32_t in) {
    const Tensor t = g_.tensors[in];
    if (t.h % grid_ != 0 || t.w % grid_ != 0)
      throw std::invalid_argument("to_float_graph(" + topology_ + "): the last map is " + std::to_string(t.h) + "x" +
                                  std::to_string(t.w) + ", not divisible into a " + std::to_string(grid_) + "x" +
                                  std::to_string(grid_) + " grid (choose an input size whose last map divides)");
    const std::uint32_t kh = t.h / grid_, kw = t.w / grid_;
    Op op;
    op.kind = OpKind::kConv2D;
    op.name = "avgpool";
    op.input0 = in;
    op.window = {kh, kw, kh, kw, 0, 0, 0, 0};
    op.weights.assign(std::size_t{t.c} * kh * kw * t.c, 0.0f);  // [Cout][kh][kw][Cin]
    for (std::uint32_t c = 0; c < t.c; ++c)
      for (std::uint32_t k = 0; k < kh * kw; ++k) op.weights[(std::size_t{c} * kh * kw + k) * t.c + c] = 1.0f / static_cast<float>(kh * kw);
    op.bias.assign(t.c, 0.0f);
    op.output = g_.add_tensor("features", grid_, grid_, t.c);
    g_.ops.push_back(std::move(op));
    return g_.ops.back().output;
  }

  std::uint32_t add(const std::string& name, std::uint32_t a, std::uint32_t b) {
    Op op;
    op.kind = OpKind::kAdd;
    op.name = name;
    op.input0 = a;
    op.input1 = b;
    op.relu = true;
    const Tensor t = g_.tensors[a];
    op.output = g_.add_tensor(name, t.h, t.w, t.c);
    g_.ops.push_back(std::move(op));
    return g_.ops.back().output;
  }

  std::string topology_;
  std::uint32_t grid_;
  std::map<std::string, torch::Tensor> tensors_;
  std::map<std::string, double> eps_;
  FloatGraph g_;
};

}  // namespace

FloatGraph to_float_graph(learn::Backbone& backbone, std::uint32_t input_h, std::uint32_t input_w) {
  if (const FloatGraph* g = graph_of(backbone)) {
    const Tensor& in = g->tensors[g->input];
    if ((input_h != 0 && input_h != in.h) || (input_w != 0 && input_w != in.w))
      throw std::invalid_argument("to_float_graph(" + backbone.topology() + "): the graph's input is " +
                                  std::to_string(in.h) + "x" + std::to_string(in.w) + ", not " +
                                  std::to_string(input_h) + "x" + std::to_string(input_w));
    return *g;
  }
  const std::string topology = backbone.topology();
  const std::vector<std::string> known = learn::backbone_topologies();
  if (std::find(known.begin(), known.end(), topology) == known.end())
    throw std::invalid_argument("to_float_graph: unknown backbone topology '" + topology + "' (known: " +
                                learn::backbone_topology_list() + ", graph backbones)");
  return Builder(backbone).build(input_h ? input_h : kDefaultInputSize, input_w ? input_w : kDefaultInputSize);
}

}  // namespace rapl::graph
