#include "trainer/graph/float_graph.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rapl::graph {
namespace {

std::string shape_string(const Tensor& t) {
  return std::to_string(t.h) + "x" + std::to_string(t.w) + "x" + std::to_string(t.c);
}

std::string op_label(const FloatGraph& g, std::size_t i) {
  const Op& op = g.ops[i];
  return "op " + std::to_string(i) + " '" + op.name + "' (" + to_string(op.kind) + ")";
}

bool all_finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

const char* to_string(OpKind kind) {
  switch (kind) {
    case OpKind::kConv2D: return "Conv2D";
    case OpKind::kMaxPool2D: return "MaxPool2D";
    case OpKind::kAdd: return "Add";
    case OpKind::kGlobalAvgPool: return "GlobalAvgPool";
    case OpKind::kFullyConnected: return "FullyConnected";
  }
  return "?";
}

std::string validate(const FloatGraph& g) {
  const std::size_t n = g.tensors.size();
  if (n == 0) return "graph has no tensors";
  if (g.input >= n) return "input tensor id " + std::to_string(g.input) + " out of range";
  if (g.output >= n) return "output tensor id " + std::to_string(g.output) + " out of range";
  for (std::size_t t = 0; t < n; ++t)
    if (g.tensors[t].elements() == 0)
      return "tensor " + std::to_string(t) + " '" + g.tensors[t].name + "' is empty";
  std::vector<bool> written(n, false);
  written[g.input] = true;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const Op& op = g.ops[i];
    const std::string label = op_label(g, i);
    const bool binary = op.kind == OpKind::kAdd;
    if (op.input0 >= n || op.output >= n || (binary && op.input1 >= n))
      return label + ": tensor id out of range";
    if (!binary && op.input1 != UINT32_MAX) return label + ": has a second input";
    if (!written[op.input0] || (binary && !written[op.input1]))
      return label + ": reads a tensor before it is written";
    if (written[op.output]) return label + ": writes tensor " + std::to_string(op.output) + " a second time";
    written[op.output] = true;
    const Tensor& in = g.tensors[op.input0];
    const Tensor& out = g.tensors[op.output];
    if (op.relu && (op.kind == OpKind::kMaxPool2D || op.kind == OpKind::kGlobalAvgPool))
      return label + ": fused ReLU is only for Conv2D, Add and FullyConnected";
    switch (op.kind) {
      case OpKind::kConv2D:
      case OpKind::kMaxPool2D: {
        const Window& w = op.window;
        if (w.kernel_h == 0 || w.kernel_w == 0 || w.stride_h == 0 || w.stride_w == 0)
          return label + ": zero kernel or stride";
        if (w.pad_top >= w.kernel_h || w.pad_bottom >= w.kernel_h || w.pad_left >= w.kernel_w ||
            w.pad_right >= w.kernel_w)
          return label + ": padding not smaller than the kernel";
        const std::uint32_t oh = artifact::window_output_size(in.h, w.pad_top, w.pad_bottom, w.kernel_h, w.stride_h);
        const std::uint32_t ow = artifact::window_output_size(in.w, w.pad_left, w.pad_right, w.kernel_w, w.stride_w);
        if (oh != out.h || ow != out.w)
          return label + ": output " + shape_string(out) + " does not match input " + shape_string(in) +
                 " under kernel/stride/padding";
        if (op.kind == OpKind::kMaxPool2D) {
          if (out.c != in.c) return label + ": max-pool changes the channel count";
          if (!op.weights.empty() || !op.bias.empty()) return label + ": max-pool has weights";
        } else {
          const std::uint64_t expect = std::uint64_t{out.c} * w.kernel_h * w.kernel_w * in.c;
          if (op.weights.size() != expect)
            return label + ": " + std::to_string(op.weights.size()) + " weights, expected " + std::to_string(expect);
          if (op.bias.size() != out.c)
            return label + ": " + std::to_string(op.bias.size()) + " biases, expected " + std::to_string(out.c);
        }
        break;
      }
      case OpKind::kAdd: {
        const Tensor& b = g.tensors[op.input1];
        if (in.h != b.h || in.w != b.w || in.c != b.c || out.h != in.h || out.w != in.w || out.c != in.c)
          return label + ": shapes " + shape_string(in) + " + " + shape_string(b) + " -> " + shape_string(out) +
                 " differ";
        if (!op.weights.empty() || !op.bias.empty()) return label + ": add has weights";
        break;
      }
      case OpKind::kGlobalAvgPool:
        if (out.h != 1 || out.w != 1 || out.c != in.c)
          return label + ": output " + shape_string(out) + " is not 1x1x" + std::to_string(in.c);
        if (!op.weights.empty() || !op.bias.empty()) return label + ": pool has weights";
        break;
      case OpKind::kFullyConnected: {
        if (out.h != 1 || out.w != 1) return label + ": output " + shape_string(out) + " is not 1x1xC";
        const std::uint64_t expect = std::uint64_t{out.c} * in.elements();
        if (op.weights.size() != expect)
          return label + ": " + std::to_string(op.weights.size()) + " weights, expected " + std::to_string(expect);
        if (op.bias.size() != out.c)
          return label + ": " + std::to_string(op.bias.size()) + " biases, expected " + std::to_string(out.c);
        break;
      }
      default:
        return label + ": unknown op kind";
    }
    if (!all_finite(op.weights) || !all_finite(op.bias)) return label + ": non-finite weight or bias";
  }
  if (!written[g.output]) return "output tensor " + std::to_string(g.output) + " is never written";
  const Preprocess& p = g.preprocess;
  if (!std::isfinite(p.pixel_scale) || p.pixel_scale <= 0) return "preprocess pixel_scale must be positive";
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(p.mean[c]) || !std::isfinite(p.stddev[c]) || p.stddev[c] <= 0)
      return "preprocess mean/stddev of channel " + std::to_string(c) + " invalid";
  return {};
}

void append_fully_connected(FloatGraph* graph, const std::string& name, std::uint32_t out_dim,
                            std::vector<float> weights, std::vector<float> bias) {
  if (graph == nullptr) throw std::invalid_argument("append_fully_connected: null graph");
  if (graph->output >= graph->tensors.size())
    throw std::invalid_argument("append_fully_connected: graph has no valid output tensor");
  if (out_dim == 0) throw std::invalid_argument("append_fully_connected '" + name + "': out_dim is 0");
  const std::uint64_t in_elements = graph->tensors[graph->output].elements();
  if (weights.size() != std::uint64_t{out_dim} * in_elements)
    throw std::invalid_argument("append_fully_connected '" + name + "': " + std::to_string(weights.size()) +
                                " weights, expected " + std::to_string(out_dim) + " x " +
                                std::to_string(in_elements));
  if (bias.size() != out_dim)
    throw std::invalid_argument("append_fully_connected '" + name + "': " + std::to_string(bias.size()) +
                                " biases, expected " + std::to_string(out_dim));
  Op op;
  op.kind = OpKind::kFullyConnected;
  op.name = name;
  op.input0 = graph->output;
  op.output = graph->add_tensor(name, 1, 1, out_dim);
  op.weights = std::move(weights);
  op.bias = std::move(bias);
  graph->ops.push_back(std::move(op));
  graph->output = graph->ops.back().output;
}

std::string to_string(const FloatGraph& g) {
  std::ostringstream s;
  auto tensor = [&](std::uint32_t id) {
    std::ostringstream t;
    t << "#" << id;
    if (id < g.tensors.size()) t << " " << shape_string(g.tensors[id]);
    else t << "?";
    return t.str();
  };
  std::uint64_t params = 0;
  for (const Op& op : g.ops) params += op.weights.size() + op.bias.size();
  s << "FloatGraph: " << g.ops.size() << " ops, " << g.tensors.size() << " tensors, " << params
    << " parameters; input " << tensor(g.input) << ", output " << tensor(g.output) << "\n";
  const Preprocess& p = g.preprocess;
  s << "preprocess: " << (p.rgb ? "RGB" : "BGR") << ", pixel_scale " << p.pixel_scale << ", mean ["
    << p.mean[0] << ", " << p.mean[1] << ", " << p.mean[2] << "], stddev [" << p.stddev[0] << ", "
    << p.stddev[1] << ", " << p.stddev[2] << "]\n";
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const Op& op = g.ops[i];
    s << i << ": " << to_string(op.kind) << " '" << op.name << "' " << tensor(op.input0);
    if (op.kind == OpKind::kAdd) s << " + " << tensor(op.input1);
    s << " -> " << tensor(op.output);
    if (op.kind == OpKind::kConv2D || op.kind == OpKind::kMaxPool2D) {
      const Window& w = op.window;
      s << " k" << w.kernel_h << "x" << w.kernel_w << " s" << w.stride_h << "x" << w.stride_w << " p"
        << w.pad_top << "," << w.pad_left << "," << w.pad_bottom << "," << w.pad_right;
    }
    if (op.relu) s << " +relu";
    s << "\n";
  }
  return s.str();
}

}  // namespace rapl::graph
