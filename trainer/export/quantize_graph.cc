#include "trainer/export/quantize_graph.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "shared/artifact/graph_builder.h"
#include "shared/quant/quantize.h"
#include "trainer/graph/float_executor.h"

namespace rapl::exporting {

namespace {

struct QuantizedLayer {
  std::vector<std::int8_t> weights;
  std::vector<float> scales;
  std::vector<std::int32_t> bias;
};

// A fully connected row's weights at a clipped scale: the step of max|w| / 127 is set by the
// row's largest weight, and one large weight on an input that is almost always near zero (a
// nearly dead feature that the standardisation folded into the head scales up) rounds every
// other weight of the row to a few levels. Over scales alpha * max|w| / 127, alpha = 1, 0.98, ...,
// 0.02, this keeps the one with the least error weighted by each input's mean square on the
// calibration frames, sum_i E[x_i^2] (w_i - s q_i)^2 (q clamped to [-127, 127]); alpha = 1 (the
// quantize_weights_per_channel_ref scale) unless another is strictly better. A row with no weight
// (all zero) gets scale 1 and zeros, as there.
void clip_row(std::span<const float> w, std::span<const double> mean_squares, std::span<std::int8_t> q, float* scale) {
  constexpr auto kMax = static_cast<float>(quant::kWeightMax);
  float max_abs = 0.0f;
  for (float v : w) max_abs = std::max(max_abs, std::abs(v));
  if (max_abs == 0.0f) {
    *scale = 1.0f;
    std::fill(q.begin(), q.end(), std::int8_t{0});
    return;
  }
  double best_error = INFINITY;
  float best = max_abs / kMax;
  for (int k = 0; k < 50; ++k) {
    const float s = static_cast<float>(1.0 - 0.02 * k) * max_abs / kMax;
    double error = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double d = static_cast<double>(w[i]) - static_cast<double>(s) * quant::quantize_weight_ref(w[i], s);
      error += mean_squares[i] * d * d;
    }
    if (error < best_error) best_error = error, best = s;
  }
  *scale = best;
  for (std::size_t i = 0; i < w.size(); ++i) q[i] = quant::quantize_weight_ref(w[i], best);
}

QuantizedLayer quantize_layer(const graph::Op& op, float input_scale, const std::vector<double>* input_mean_squares) {
  const std::size_t cout = op.bias.size();
  if (cout == 0 || op.weights.size() % cout != 0) {
    throw std::runtime_error("export: op " + op.name + " has " + std::to_string(op.weights.size()) +
                             " weights for " + std::to_string(cout) + " output channels");
  }
  QuantizedLayer q;
  q.weights.resize(op.weights.size());
  q.scales.resize(cout);
  q.bias.resize(cout);
  if (input_mean_squares == nullptr) {
    quant::quantize_weights_per_channel_ref(op.weights, q.weights, q.scales);
  } else {
    const std::size_t per = op.weights.size() / cout;
    if (input_mean_squares->size() != per) {
      throw std::invalid_argument("export: op " + op.name + " has " + std::to_string(per) + " inputs but " +
                                  std::to_string(input_mean_squares->size()) + " calibrated mean squares");
    }
    for (std::size_t c = 0; c < cout; ++c) {
      clip_row(std::span<const float>(op.weights).subspan(c * per, per), *input_mean_squares,
               std::span<std::int8_t>(q.weights).subspan(c * per, per), &q.scales[c]);
    }
  }
  quant::quantize_bias_ref(op.bias, input_scale, q.scales, q.bias);
  for (std::size_t c = 0; c < cout; ++c) {
    if (q.bias[c] >= artifact::kMaxAbsBias || q.bias[c] <= -artifact::kMaxAbsBias) {
      throw std::runtime_error("export: op " + op.name + " channel " + std::to_string(c) + ": bias " +
                               std::to_string(op.bias[c]) + " is beyond the int32 range the format allows at input scale " +
                               std::to_string(input_scale) + " (activation range too narrow?)");
    }
  }
  return q;
}

}  // namespace

artifact::EncoderGraph quantize_graph(const graph::FloatGraph& g, const std::vector<Range>& ranges,
                                      const std::vector<std::vector<double>>& input_mean_squares) {
  if (const std::string err = graph::validate(g); !err.empty()) throw std::runtime_error("export: " + err);
  if (ranges.size() != g.tensors.size()) {
    throw std::invalid_argument("export: " + std::to_string(ranges.size()) + " ranges for " +
                                std::to_string(g.tensors.size()) + " tensors");
  }
  if (!input_mean_squares.empty() && input_mean_squares.size() != g.tensors.size()) {
    throw std::invalid_argument("export: " + std::to_string(input_mean_squares.size()) + " mean-square vectors for " +
                                std::to_string(g.tensors.size()) + " tensors");
  }
  artifact::GraphBuilder b;
  std::vector<quant::AffineParams> params(g.tensors.size());
  for (std::size_t id = 0; id < g.tensors.size(); ++id) {
    const Range r = ranges[id];
    if (!(r.min <= r.max) || !std::isfinite(r.min) || !std::isfinite(r.max)) {
      throw std::runtime_error("export: tensor '" + g.tensors[id].name + "' has an invalid range [" +
                               std::to_string(r.min) + ", " + std::to_string(r.max) + "]");
    }
    params[id] = quant::choose_activation_params_ref(r.min, r.max);
  }
  for (const graph::Op& op : g.ops) {  // max-pool keeps its input's quantization exactly
    if (op.kind == graph::OpKind::kMaxPool2D) params[op.output] = params[op.input0];
  }
  for (std::size_t id = 0; id < g.tensors.size(); ++id) {
    const graph::Tensor& t = g.tensors[id];
    b.add_tensor(t.h, t.w, t.c, params[id].scale, params[id].zero_point);
  }
  b.set_input(g.input);
  b.set_output(g.output);
  for (const graph::Op& op : g.ops) {
    switch (op.kind) {
      case graph::OpKind::kConv2D: {
        const QuantizedLayer q = quantize_layer(op, params[op.input0].scale, nullptr);
        b.conv2d(op.input0, op.output, op.window, op.relu, q.weights, q.bias, q.scales);
        break;
      }
      case graph::OpKind::kFullyConnected: {
        const bool weighed = !input_mean_squares.empty() && !input_mean_squares[op.input0].empty();
        const QuantizedLayer q =
            quantize_layer(op, params[op.input0].scale, weighed ? &input_mean_squares[op.input0] : nullptr);
        b.fully_connected(op.input0, op.output, op.relu, q.weights, q.bias, q.scales);
        break;
      }
      case graph::OpKind::kMaxPool2D:
        b.max_pool2d(op.input0, op.output, op.window);
        break;
      case graph::OpKind::kAdd:
        b.add(op.input0, op.input1, op.output, op.relu);
        break;
      case graph::OpKind::kGlobalAvgPool:
        b.global_avg_pool(op.input0, op.output);
        break;
    }
  }
  artifact::EncoderGraph out;
  if (const std::string err = b.finish(&out); !err.empty()) throw std::runtime_error("export: quantized graph: " + err);
  return out;
}

artifact::EncoderGraph calibrate_and_quantize(const graph::FloatGraph& g, const std::vector<std::vector<float>>& inputs,
                                              CalibrationMethod method, double percentile, std::uint64_t seed) {
  graph::FloatExecutor ex(g);
  RangeObserver obs(ex.graph(), seed);
  for (const std::vector<float>& x : inputs) {
    ex.run(x);
    obs.observe_frame(ex);
  }
  return quantize_graph(ex.graph(), obs.ranges(method, percentile), obs.fc_input_mean_squares());
}

artifact::InputSpecRecord input_spec(const graph::FloatGraph& g) {
  const graph::Tensor& in = g.tensors.at(g.input);
  artifact::InputSpecRecord s{};
  s.width_px = in.w;
  s.height_px = in.h;
  s.channels = in.c;
  s.channel_order = static_cast<std::uint32_t>(g.preprocess.rgb ? artifact::ChannelOrder::kRgb : artifact::ChannelOrder::kBgr);
  s.resize = static_cast<std::uint32_t>(artifact::ResizeMethod::kArea);
  s.pixel_scale = g.preprocess.pixel_scale;
  for (int c = 0; c < 4; ++c) {
    s.mean[c] = c < 3 ? g.preprocess.mean[c] : 0.0f;
    s.stddev[c] = c < 3 ? g.preprocess.stddev[c] : 1.0f;
  }
  return s;
}

artifact::ReferenceSet quantize_references(const std::vector<std::vector<float>>& demos, std::uint32_t dim) {
  if (demos.empty()) throw std::runtime_error("export: no demonstrations");
  artifact::ReferenceSet refs;
  refs.dim = dim;
  for (std::size_t k = 0; k < demos.size(); ++k) {
    const std::vector<float>& d = demos[k];
    if (d.empty() || d.size() % dim != 0) {
      throw std::runtime_error("export: demo " + std::to_string(k) + " has " + std::to_string(d.size()) +
                               " values, not a positive multiple of " + std::to_string(dim));
    }
    const std::size_t frames = d.size() / dim;
    for (std::size_t t = 0; t < frames; ++t) {
      const float* row = d.data() + t * dim;
      float amax = 0.0f;
      for (std::uint32_t i = 0; i < dim; ++i) {
        if (!std::isfinite(row[i])) {
          throw std::runtime_error("export: demo " + std::to_string(k) + " frame " + std::to_string(t) +
                                   ": non-finite embedding");
        }
        amax = std::max(amax, std::fabs(row[i]));
      }
      if (amax == 0.0f) {
        throw std::runtime_error("export: demo " + std::to_string(k) + " frame " + std::to_string(t) +
                                 ": zero embedding (the cosine cost is undefined)");
      }
    }
    // Each frame is one symmetric channel, by the weights' rule.
    refs.lengths.push_back(static_cast<std::uint32_t>(frames));
    const std::size_t values = refs.values.size(), scales = refs.scales.size();
    refs.values.resize(values + d.size());
    refs.scales.resize(scales + frames);
    quant::quantize_weights_per_channel_ref(d, std::span(refs.values).subspan(values),
                                            std::span(refs.scales).subspan(scales));
  }
  return refs;
}

}  // namespace rapl::exporting
