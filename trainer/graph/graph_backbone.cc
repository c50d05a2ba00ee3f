#include "trainer/graph/graph_backbone.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <stdexcept>

#include "trainer/graph/onnx_import.h"
#include "trainer/learn/backbone.h"

namespace rapl::graph {
namespace {
namespace F = torch::nn::functional;

torch::Tensor from_vector(const std::vector<float>& v) {
  return torch::from_blob(const_cast<float*>(v.data()), {static_cast<long>(v.size())}, torch::kFloat32).clone();
}

bool symmetric(const Window& w) { return w.pad_top == w.pad_bottom && w.pad_left == w.pad_right; }

class GraphBackbone : public learn::Backbone {
 public:
  GraphBackbone(FloatGraph graph, std::string topology) : graph_(std::move(graph)), topology_(std::move(topology)) {
    const std::string problem = validate(graph_);
    if (!problem.empty()) throw std::invalid_argument("graph backbone '" + topology_ + "': " + problem);
    const Tensor& out = graph_.tensors[graph_.output];
    if (out.h != 1 || out.w != 1)
      throw std::invalid_argument("graph backbone '" + topology_ + "': output is a map, not a feature vector");
    if (graph_.tensors[graph_.input].c != 3)
      throw std::invalid_argument("graph backbone '" + topology_ + "': input must have 3 channels");
    std::vector<std::int64_t> structure = {graph_.input, graph_.output, graph_.preprocess.rgb ? 1 : 0};
    for (const Tensor& t : graph_.tensors) structure.insert(structure.end(), {t.h, t.w, t.c});
    for (std::size_t i = 0; i < graph_.ops.size(); ++i) {
      const Op& op = graph_.ops[i];
      const Window& w = op.window;
      structure.insert(structure.end(), {static_cast<std::int64_t>(op.kind), op.input0, op.input1, op.output,
                                         op.relu ? 1 : 0, w.kernel_h, w.kernel_w, w.stride_h, w.stride_w, w.pad_top,
                                         w.pad_left, w.pad_bottom, w.pad_right});
      torch::Tensor weight, bias;
      const Tensor& ti = graph_.tensors[op.input0];
      const Tensor& to = graph_.tensors[op.output];
      if (op.kind == OpKind::kConv2D) {  // ours [Cout][kh][kw][Cin] -> torch [Cout][Cin][kh][kw]
        weight = from_vector(op.weights).view({to.c, w.kernel_h, w.kernel_w, ti.c}).permute({0, 3, 1, 2}).contiguous();
      } else if (op.kind == OpKind::kFullyConnected) {
        weight = from_vector(op.weights).view({to.c, static_cast<long>(ti.elements())});
      }
      if (weight.defined()) {
        bias = from_vector(op.bias);
        weights_.push_back(register_buffer("op" + std::to_string(i) + "_weight", weight));
        biases_.push_back(register_buffer("op" + std::to_string(i) + "_bias", bias));
      } else {
        weights_.emplace_back();
        biases_.emplace_back();
      }
    }
    const Preprocess& p = graph_.preprocess;
    mean_ = register_buffer("preprocess_mean", torch::tensor({p.mean[0], p.mean[1], p.mean[2]}).view({1, 3, 1, 1}));
    stddev_ = register_buffer("preprocess_stddev",
                              torch::tensor({p.stddev[0], p.stddev[1], p.stddev[2]}).view({1, 3, 1, 1}));
    scale_ = register_buffer("preprocess_scale", torch::tensor({p.pixel_scale * 255.0f}));
    structure_ = register_buffer("graph_structure", torch::tensor(structure, torch::kInt64));
    eval();
  }

  torch::Tensor forward(torch::Tensor images) override {
    if (images.dim() != 4 || images.size(1) != 3)
      throw std::invalid_argument("graph backbone '" + topology_ + "': expected N x 3 x H x W images, got " +
                                  c10::str(images.sizes()));
    torch::Tensor x = images.to(torch::kFloat32);
    if (!graph_.preprocess.rgb) x = x.flip({1});
    x = (x * scale_ - mean_) / stddev_;
    std::vector<torch::Tensor> v(graph_.tensors.size());
    v[graph_.input] = x;
    for (std::size_t i = 0; i < graph_.ops.size(); ++i) {
      const Op& op = graph_.ops[i];
      const Window& w = op.window;
      torch::Tensor in = v[op.input0], y;
      switch (op.kind) {
        case OpKind::kConv2D: {
          const std::vector<long> stride = {w.stride_h, w.stride_w};
          if (symmetric(w)) {
            y = torch::conv2d(in, weights_[i], biases_[i], stride, std::vector<long>{w.pad_top, w.pad_left});
          } else {
            in = F::pad(in, F::PadFuncOptions({w.pad_left, w.pad_right, w.pad_top, w.pad_bottom}));
            y = torch::conv2d(in, weights_[i], biases_[i], stride);
          }
          break;
        }
        case OpKind::kMaxPool2D: {
          const std::vector<long> kernel = {w.kernel_h, w.kernel_w}, stride = {w.stride_h, w.stride_w};
          if (symmetric(w) && 2 * w.pad_top <= w.kernel_h && 2 * w.pad_left <= w.kernel_w) {
            y = torch::max_pool2d(in, kernel, stride, std::vector<long>{w.pad_top, w.pad_left});
          } else {  // padding never wins
            in = F::pad(in, F::PadFuncOptions({w.pad_left, w.pad_right, w.pad_top, w.pad_bottom})
                                .value(-std::numeric_limits<double>::infinity()));
            y = torch::max_pool2d(in, kernel, stride);
          }
          break;
        }
        case OpKind::kAdd:
          y = in + v[op.input1];
          break;
        case OpKind::kGlobalAvgPool:
          y = in.mean({2, 3}, /*keepdim=*/true);
          break;
        case OpKind::kFullyConnected: {
          const Tensor& ti = graph_.tensors[op.input0];
          if (in.size(2) != ti.h || in.size(3) != ti.w)
            throw std::invalid_argument("graph backbone '" + topology_ + "': op '" + op.name + "' needs a " +
                                        std::to_string(ti.h) + "x" + std::to_string(ti.w) + " map (input " +
                                        std::to_string(graph_.tensors[graph_.input].h) + "x" +
                                        std::to_string(graph_.tensors[graph_.input].w) + "), got " +
                                        std::to_string(in.size(2)) + "x" + std::to_string(in.size(3)));
          y = torch::linear(in.permute({0, 2, 3, 1}).flatten(1), weights_[i], biases_[i]);
          y = y.view({y.size(0), y.size(1), 1, 1});
          break;
        }
      }
      if (op.relu) y = torch::relu(y);
      v[op.output] = y;
    }
    return v[graph_.output].flatten(1);
  }

  std::string topology() const override { return topology_; }
  int feature_dim() const override { return static_cast<int>(graph_.tensors[graph_.output].c); }
  const FloatGraph& graph() const { return graph_; }

 private:
  FloatGraph graph_;
  std::string topology_;
  std::vector<torch::Tensor> weights_, biases_;
  torch::Tensor mean_, stddev_, scale_, structure_;
};

}  // namespace

std::shared_ptr<learn::Backbone> make_graph_backbone(FloatGraph graph, std::string topology) {
  return std::make_shared<GraphBackbone>(std::move(graph), std::move(topology));
}

const FloatGraph* graph_of(const learn::Backbone& backbone) {
  const auto* g = dynamic_cast<const GraphBackbone*>(&backbone);
  return g ? &g->graph() : nullptr;
}

std::shared_ptr<learn::Backbone> load_backbone_any(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".onnx") return learn::load_backbone(file);
  FloatGraph g = import_onnx(file);
  try {
    return make_graph_backbone(std::move(g), "onnx:" + file.stem().string());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

}  // namespace rapl::graph
