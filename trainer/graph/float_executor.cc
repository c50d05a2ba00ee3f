#include "trainer/graph/float_executor.h"

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace rapl::graph {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMatrix>;
using Map = Eigen::Map<RowMatrix>;

bool is_pointwise(const Window& w) {
  return w.kernel_h == 1 && w.kernel_w == 1 && w.stride_h == 1 && w.stride_w == 1 && w.pad_top == 0 &&
         w.pad_left == 0 && w.pad_bottom == 0 && w.pad_right == 0;
}

// Patches of an HWC image, one row per output pixel in [ky][kx][c] order (the weights' order);
// padded positions are zero.
void im2col(const float* in, const Tensor& ti, const Window& w, const Tensor& to, float* patches) {
  const std::size_t c = ti.c, row_len = std::size_t{w.kernel_w} * c;
  float* row = patches;
  for (std::uint32_t oy = 0; oy < to.h; ++oy) {
    for (std::uint32_t ox = 0; ox < to.w; ++ox) {
      for (std::uint32_t ky = 0; ky < w.kernel_h; ++ky) {
        float* dst = row + ky * row_len;
        const long iy = static_cast<long>(oy) * w.stride_h - w.pad_top + ky;
        if (iy < 0 || iy >= static_cast<long>(ti.h)) {
          std::fill(dst, dst + row_len, 0.0f);
          continue;
        }
        for (std::uint32_t kx = 0; kx < w.kernel_w; ++kx) {
          const long ix = static_cast<long>(ox) * w.stride_w - w.pad_left + kx;
          if (ix < 0 || ix >= static_cast<long>(ti.w)) {
            std::fill(dst + kx * c, dst + (kx + 1) * c, 0.0f);
          } else {
            std::memcpy(dst + kx * c, in + (static_cast<std::size_t>(iy) * ti.w + ix) * c, c * sizeof(float));
          }
        }
      }
      row += w.kernel_h * row_len;
    }
  }
}

void conv2d(const Op& op, const float* in, const Tensor& ti, const Tensor& to, float* out,
            std::vector<float>& scratch) {
  const Eigen::Index m = Eigen::Index{to.h} * to.w;
  const Eigen::Index k = Eigen::Index{op.window.kernel_h} * op.window.kernel_w * ti.c;
  const float* patches = in;
  if (!is_pointwise(op.window)) {
    if (scratch.size() < static_cast<std::size_t>(m * k)) scratch.resize(static_cast<std::size_t>(m * k));
    im2col(in, ti, op.window, to, scratch.data());
    patches = scratch.data();
  }
  ConstMap p(patches, m, k);
  ConstMap w(op.weights.data(), to.c, k);
  Map o(out, m, to.c);
  o.noalias() = p * w.transpose();
  o.rowwise() += Eigen::Map<const Eigen::RowVectorXf>(op.bias.data(), to.c);
  if (op.relu) o = o.cwiseMax(0.0f);
}

void max_pool2d(const Op& op, const float* in, const Tensor& ti, const Tensor& to, float* out) {
  const Window& w = op.window;
  const std::size_t c = ti.c;
  for (std::uint32_t oy = 0; oy < to.h; ++oy) {
    for (std::uint32_t ox = 0; ox < to.w; ++ox) {
      float* dst = out + (std::size_t{oy} * to.w + ox) * c;
      std::fill(dst, dst + c, -std::numeric_limits<float>::infinity());
      for (std::uint32_t ky = 0; ky < w.kernel_h; ++ky) {
        const long iy = static_cast<long>(oy) * w.stride_h - w.pad_top + ky;
        if (iy < 0 || iy >= static_cast<long>(ti.h)) continue;  // padding never wins
        for (std::uint32_t kx = 0; kx < w.kernel_w; ++kx) {
          const long ix = static_cast<long>(ox) * w.stride_w - w.pad_left + kx;
          if (ix < 0 || ix >= static_cast<long>(ti.w)) continue;
          const float* src = in + (static_cast<std::size_t>(iy) * ti.w + ix) * c;
          for (std::size_t i = 0; i < c; ++i) dst[i] = std::max(dst[i], src[i]);
        }
      }
    }
  }
}

}  // namespace

FloatExecutor::FloatExecutor(FloatGraph graph) : graph_(std::move(graph)) {
  const std::string problem = validate(graph_);
  if (!problem.empty()) throw std::invalid_argument("FloatExecutor: invalid graph: " + problem);
  values_.resize(graph_.tensors.size());
  for (std::size_t i = 0; i < graph_.tensors.size(); ++i) values_[i].assign(graph_.tensors[i].elements(), 0.0f);
  std::size_t most = 0;
  for (const Op& op : graph_.ops) {
    if (op.kind != OpKind::kConv2D || is_pointwise(op.window)) continue;
    const Tensor& to = graph_.tensors[op.output];
    most = std::max<std::size_t>(most, std::size_t{to.h} * to.w * op.window.kernel_h * op.window.kernel_w *
                                           graph_.tensors[op.input0].c);
  }
  scratch_.resize(most);
}

void FloatExecutor::run(std::span<const float> input_hwc) {
  std::vector<float>& x = values_[graph_.input];
  if (input_hwc.size() != x.size())
    throw std::invalid_argument("FloatExecutor::run: input has " + std::to_string(input_hwc.size()) +
                                " values, the graph's input tensor " + std::to_string(x.size()));
  std::copy(input_hwc.begin(), input_hwc.end(), x.begin());
  for (const Op& op : graph_.ops) {
    const Tensor& ti = graph_.tensors[op.input0];
    const Tensor& to = graph_.tensors[op.output];
    const float* in = values_[op.input0].data();
    float* out = values_[op.output].data();
    const std::size_t n = values_[op.output].size();
    switch (op.kind) {
      case OpKind::kConv2D:
        conv2d(op, in, ti, to, out, scratch_);
        break;
      case OpKind::kMaxPool2D:
        max_pool2d(op, in, ti, to, out);
        break;
      case OpKind::kAdd: {
        const float* b = values_[op.input1].data();
        if (op.relu) {
          for (std::size_t i = 0; i < n; ++i) out[i] = std::max(in[i] + b[i], 0.0f);
        } else {
          for (std::size_t i = 0; i < n; ++i) out[i] = in[i] + b[i];
        }
        break;
      }
      case OpKind::kGlobalAvgPool: {
        const std::size_t c = ti.c, pixels = std::size_t{ti.h} * ti.w;
        std::vector<double> sum(c, 0.0);
        for (std::size_t p = 0; p < pixels; ++p)
          for (std::size_t i = 0; i < c; ++i) sum[i] += in[p * c + i];
        for (std::size_t i = 0; i < c; ++i) out[i] = static_cast<float>(sum[i] / static_cast<double>(pixels));
        break;
      }
      case OpKind::kFullyConnected: {
        const Eigen::Index cin = static_cast<Eigen::Index>(ti.elements());
        Eigen::Map<Eigen::VectorXf> y(out, to.c);
        y.noalias() = ConstMap(op.weights.data(), to.c, cin) * Eigen::Map<const Eigen::VectorXf>(in, cin);
        y += Eigen::Map<const Eigen::VectorXf>(op.bias.data(), to.c);
        if (op.relu) y = y.cwiseMax(0.0f);
        break;
      }
    }
  }
}

std::span<const float> FloatExecutor::tensor(std::uint32_t id) const {
  if (id >= values_.size())
    throw std::out_of_range("FloatExecutor::tensor: id " + std::to_string(id) + " out of range");
  return values_[id];
}

std::vector<float> preprocess_frame(const FloatGraph& graph, const cv::Mat& bgr) {
  if (graph.input >= graph.tensors.size()) throw std::invalid_argument("preprocess_frame: graph has no input tensor");
  const Tensor& t = graph.tensors[graph.input];
  if (t.c != 3) throw std::invalid_argument("preprocess_frame: input tensor has " + std::to_string(t.c) + " channels, expected 3");
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("preprocess_frame: expected a non-empty 8-bit 3-channel BGR frame");
  cv::Mat sized = bgr;
  if (bgr.rows != static_cast<int>(t.h) || bgr.cols != static_cast<int>(t.w))
    cv::resize(bgr, sized, cv::Size(static_cast<int>(t.w), static_cast<int>(t.h)), 0, 0, cv::INTER_AREA);
  const Preprocess& p = graph.preprocess;
  std::vector<float> out(t.elements());
  float* dst = out.data();
  for (int y = 0; y < sized.rows; ++y) {
    const std::uint8_t* row = sized.ptr<std::uint8_t>(y);
    for (int x = 0; x < sized.cols; ++x, row += 3, dst += 3) {
      for (int c = 0; c < 3; ++c) {
        const std::uint8_t pixel = row[p.rgb ? 2 - c : c];
        dst[c] = (static_cast<float>(pixel) * p.pixel_scale - p.mean[c]) / p.stddev[c];
      }
    }
  }
  return out;
}

}  // namespace rapl::graph
