#pragma once
// Synthetic .rapl artifacts for the reward runtime's tests, benchmark and CLI test: a random-weight
// int8 encoder (tests/firmware/nn/random_graph.h: the small-resnet topology, then a standardising
// FC head calibrated on the synthetic frames, see append_standardizing_head) and a
// reference set made by encoding synthetic "expert demo" videos with that encoder, each frame
// quantized with its own symmetric scale as the trainer's export does. Frames are a textured
// background with a coloured disc moving along a path (scene_frame), so embeddings change along
// a video and demos differ.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/nn/encoder.h"
#include "shared/artifact/artifact.h"
#include "shared/random/rng.h"
#include "tests/firmware/nn/random_graph.h"

namespace rapl::reward::testing {

struct SyntheticSpec {
  int input_size = 32;      // encoder input, square
  int head_dim = 16;        // embedding dimension
  int demos = 3;
  int demo_length = 12;     // frames per demo
  int max_frames = 40;
  double epsilon = 0.1;
  double tolerance = 1e-6;
  std::uint32_t max_iterations = 1000;
  artifact::ResizeMethod resize = artifact::ResizeMethod::kArea;
  artifact::ChannelOrder order = artifact::ChannelOrder::kRgb;
  double reward_scale = 1.0;
  double reward_offset = 0.0;
  std::uint64_t seed = 7;
};

// A BGR frame (h x w x 3, contiguous): a smooth background, a fine texture and a disc at a position
// given by phase in [0, 1] on a path that depends on variant.
inline std::vector<std::uint8_t> scene_frame(int w, int h, double phase, double variant) {
  std::vector<std::uint8_t> f(static_cast<std::size_t>(w) * h * 3);
  const double cx = (0.15 + 0.7 * phase) * w;
  const double cy = (0.2 + 0.6 * (0.5 + 0.5 * std::sin(3.0 * phase + variant))) * h;
  const double r = 0.18 * std::min(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &f[(static_cast<std::size_t>(y) * w + x) * 3];
      const double u = static_cast<double>(x) / w, v = static_cast<double>(y) / h;
      const int tex = ((x / 3 + y / 3) % 2) * 12;
      p[0] = static_cast<std::uint8_t>(60 + 80 * u + tex);
      p[1] = static_cast<std::uint8_t>(90 + 60 * v + tex);
      p[2] = static_cast<std::uint8_t>(120 + 40 * variant * (1 - u));
      const double d = std::hypot(x - cx, y - cy);
      if (d < r) {
        p[0] = static_cast<std::uint8_t>(30 + 40 * variant);
        p[1] = 40;
        p[2] = 230;
      }
    }
  return f;
}

// RGB <-> BGR of a contiguous 3-channel image.
inline std::vector<std::uint8_t> swap_red_blue(std::vector<std::uint8_t> f) {
  for (std::size_t i = 0; i + 2 < f.size(); i += 3) std::swap(f[i], f[i + 2]);
  return f;
}

// The default backbone as the runtime sees it (trainer/learn/backbone.cc "small-resnet": conv3x3 s2
// stem 16, max-pool, BasicBlocks 16-32-64-128, global average pool, 112x112 RGB) with a 128 -> 32
// head, 10 demos x 50 frames, episodes of up to 64 frames, epsilon 0.1 (the trainer's default).
inline SyntheticSpec default_backbone_spec() {
  SyntheticSpec s;
  s.input_size = 112;
  s.head_dim = 32;
  s.demos = 10;
  s.demo_length = 50;
  s.max_frames = 64;
  s.epsilon = 0.1;
  s.tolerance = 1e-6;
  return s;
}

inline artifact::InputSpecRecord input_spec_for(const SyntheticSpec& s) {
  artifact::InputSpecRecord in{};
  in.width_px = in.height_px = static_cast<std::uint32_t>(s.input_size);
  in.channels = 3;
  in.channel_order = static_cast<std::uint32_t>(s.order);
  in.resize = static_cast<std::uint32_t>(s.resize);
  in.pixel_scale = 1.0f / 255;
  for (int c = 0; c < 4; ++c) {
    in.mean[c] = c < 3 ? 0.5f : 0.f;
    in.stddev[c] = c < 3 ? 0.25f : 1.f;
  }
  return in;
}

// Quantizes one embedding with a symmetric per-frame scale (real = scale * q).
inline void quantize_embedding(const std::vector<float>& e, std::vector<std::int8_t>* values, std::vector<float>* scales) {
  float amax = 0;
  for (float v : e) amax = std::max(amax, std::fabs(v));
  const float scale = amax > 0 ? amax / 127.f : 1.f;
  for (float v : e) values->push_back(static_cast<std::int8_t>(std::clamp(std::lround(v / scale), -127l, 127l)));
  scales->push_back(scale);
}

// Appends a fully connected head (pooled features -> dim) to a backbone graph the way the trainer's
// export folds feature standardisation into the head (ARCHITECTURE.md §4): e = A (x - mu) / sigma
// with A random Gaussian, mu and sigma the per-channel mean and deviation of the backbone's output
// over `calibration` (int8 outputs of the backbone, one vector per frame). The output scale is set
// from the calibration range. Without this, random pooled features are nearly collinear (cosine
// cost ~ 0) and the OT would have nothing to discriminate.
inline void append_standardizing_head(artifact::EncoderGraph* g, const std::vector<std::vector<std::int8_t>>& calibration,
                                      int dim, Rng& rng) {
  const artifact::TensorRecord in = g->tensors[g->output_tensor];
  const int c_in = static_cast<int>(artifact::element_count(in));
  const double n = static_cast<double>(calibration.size());
  std::vector<double> mu(c_in, 0.0), sigma(c_in, 0.0);
  for (const auto& q : calibration)
    for (int i = 0; i < c_in; ++i) mu[i] += in.scale * (q[i] - in.zero_point) / n;
  for (const auto& q : calibration)
    for (int i = 0; i < c_in; ++i) sigma[i] += std::pow(in.scale * (q[i] - in.zero_point) - mu[i], 2) / n;
  double max_sigma = 0;
  for (double& v : sigma) max_sigma = std::max(max_sigma, v = std::sqrt(v));
  // Float head W (dim x c_in) and bias b; dead channels (no variation) get weight 0.
  std::vector<double> w(static_cast<std::size_t>(dim) * c_in), b(dim, 0.0);
  for (int c = 0; c < dim; ++c)
    for (int i = 0; i < c_in; ++i) {
      const double a = rng.normal(0.0, 1.0 / std::sqrt(double(c_in)));
      w[c * c_in + i] = sigma[i] > 1e-3 * max_sigma ? a / sigma[i] : 0.0;
      b[c] -= w[c * c_in + i] * mu[i];
    }
  double e_max = 0;
  for (const auto& q : calibration)
    for (int c = 0; c < dim; ++c) {
      double e = b[c];
      for (int i = 0; i < c_in; ++i) e += w[c * c_in + i] * in.scale * (q[i] - in.zero_point);
      e_max = std::max(e_max, std::fabs(e));
    }
  std::vector<std::int8_t> wq(w.size());
  std::vector<std::int32_t> bq(dim);
  std::vector<float> ws(dim);
  for (int c = 0; c < dim; ++c) {
    double m = 0;
    for (int i = 0; i < c_in; ++i) m = std::max(m, std::fabs(w[c * c_in + i]));
    ws[c] = m > 0 ? static_cast<float>(m / 127) : 1.f;
    for (int i = 0; i < c_in; ++i) wq[c * c_in + i] = static_cast<std::int8_t>(std::lround(w[c * c_in + i] / ws[c]));
    bq[c] = static_cast<std::int32_t>(std::lround(b[c] / (double(in.scale) * ws[c])));
  }
  // Append tensor, blob ranges (weights 64-aligned, bias and scales 4-aligned) and the op.
  artifact::TensorRecord out{};
  out.dims[0] = out.dims[1] = out.dims[2] = 1;
  out.dims[3] = static_cast<std::uint32_t>(dim);
  out.scale = static_cast<float>(std::max(e_max, 1e-6) * 1.25 / 127);
  out.zero_point = 0;
  g->tensors.push_back(out);
  auto append = [&](const void* data, std::size_t bytes, std::size_t align) {
    g->weights.resize((g->weights.size() + align - 1) / align * align, 0);
    const std::uint64_t at = g->weights.size();
    g->weights.resize(at + bytes);
    std::memcpy(g->weights.data() + at, data, bytes);
    return at;
  };
  artifact::OpRecord op{};
  op.type = static_cast<std::uint32_t>(artifact::OpType::kFullyConnected);
  op.input0 = g->output_tensor;
  op.input1 = artifact::kNoTensor;
  op.output = static_cast<std::uint32_t>(g->tensors.size() - 1);
  op.kernel_h = op.kernel_w = op.stride_h = op.stride_w = 1;
  op.weights_offset = append(wq.data(), wq.size(), 64);
  op.bias_offset = append(bq.data(), bq.size() * 4, 4);
  op.weight_scales_offset = append(ws.data(), ws.size() * 4, 4);
  g->ops.push_back(op);
  g->output_tensor = op.output;
  if (!artifact::validate_graph(*g).empty()) std::abort();
}

// Frames of demo k (phase along the path, variant 0.3 k), rendered at size x size, BGR.
inline std::vector<std::uint8_t> demo_frame(int size, int k, int t, int length) {
  return scene_frame(size, size, t / double(std::max(1, length - 1)), 0.3 * k);
}

inline artifact::Artifact make_synthetic_artifact(const SyntheticSpec& s) {
  nn::testing::RandomGraphMaker maker(s.seed);
  artifact::Artifact a;
  a.producer = {"rapl test", {0, 1, 0}};
  a.graph = maker.make(nn::testing::small_resnet_spec(s.input_size));  // backbone, pooled output
  a.input = input_spec_for(s);
  a.ot = artifact::OtParamsRecord{s.epsilon, s.tolerance, s.max_iterations, 0, static_cast<std::uint32_t>(s.max_frames), 0};
  a.reward = {s.reward_scale, s.reward_offset};
  auto encoder_for = [&](nn::Int8Encoder* enc) {
    std::string err;
    // Every ISA is bit-exact to the reference (docs/int8.md): the fastest gives the same references.
    if (enc->init(a.graph, nn::best_isa(), &err) != nn::EncoderStatus::kOk ||
        enc->set_input_spec(a.input) != nn::EncoderStatus::kOk)
      std::abort();
  };
  auto in_spec_order = [&](std::vector<std::uint8_t> f) {
    return s.order == artifact::ChannelOrder::kRgb ? swap_red_blue(std::move(f)) : f;
  };
  // Calibrate the head on the demos' frames plus frames between the demos' paths.
  {
    nn::Int8Encoder backbone;
    encoder_for(&backbone);
    std::vector<std::vector<std::int8_t>> calibration;
    for (int k = 0; k < s.demos + 1; ++k)
      for (int t = 0; t < s.demo_length; ++t) {
        backbone.set_input_pixels(in_spec_order(scene_frame(s.input_size, s.input_size, t / double(std::max(1, s.demo_length - 1)),
                                                            0.3 * k - 0.15)));
        backbone.run();
        calibration.emplace_back(backbone.output().begin(), backbone.output().end());
      }
    append_standardizing_head(&a.graph, calibration, s.head_dim, maker.rng());
  }
  // Reference set: encode each demo's frames (rendered at the input size, in the spec's order).
  nn::Int8Encoder enc;
  encoder_for(&enc);
  a.references.dim = static_cast<std::uint32_t>(enc.output_elements());
  std::vector<float> e(enc.output_elements());
  for (int k = 0; k < s.demos; ++k) {
    a.references.lengths.push_back(static_cast<std::uint32_t>(s.demo_length));
    for (int t = 0; t < s.demo_length; ++t) {
      enc.set_input_pixels(in_spec_order(demo_frame(s.input_size, k, t, s.demo_length)));
      enc.run();
      enc.output_real(e);
      quantize_embedding(e, &a.references.values, &a.references.scales);
    }
  }
  return a;
}

}  // namespace rapl::reward::testing
