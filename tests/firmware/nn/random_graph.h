#pragma once
// Synthetic int8 encoder graphs with random weights for tests and benchmarks: the trainer's
// "small-resnet" backbone (conv3x3 s2 stem 16ch + ReLU, maxpool 3x3 s2, 4 stages x 1 BasicBlock
// 16-32-64-128, global average pool; "small-resnet-wide" has 16-32-96-192) and torchvision's
// ResNet-18 topology (conv7x7 s2 stem 64ch, maxpool 3x3 s2, 4 stages x 2 BasicBlocks
// 64-128-256-512, global average pool), BatchNorm folded (so every conv has a bias). Scales are
// chosen so activations use the int8 range without saturating everywhere (weights
// ~U[-127,127], outputs ~30 steps of deviation).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "shared/artifact/graph_builder.h"
#include "shared/random/rng.h"

namespace rapl::nn::testing {

struct BackboneSpec {
  int input_size = 112;
  int stem_channels = 16;
  int stem_kernel = 3;
  std::vector<int> widths{16, 32, 64, 128};
  int blocks_per_stage = 1;
  int head_dim = 0;  // > 0: a fully connected head after the pool
};

inline BackboneSpec small_resnet_spec(int input_size = 112) { return BackboneSpec{input_size, 16, 3, {16, 32, 64, 128}, 1, 0}; }
/// "small-resnet-wide": the same with the last two stages wider (16-32-96-192).
inline BackboneSpec small_resnet_wide_spec(int input_size = 112) { return BackboneSpec{input_size, 16, 3, {16, 32, 96, 192}, 1, 0}; }
inline BackboneSpec resnet18_spec(int input_size = 112) { return BackboneSpec{input_size, 64, 7, {64, 128, 256, 512}, 2, 0}; }

class RandomGraphMaker {
 public:
  explicit RandomGraphMaker(std::uint64_t seed) : rng_(seed) {}

  artifact::EncoderGraph make(const BackboneSpec& spec) {
    b_ = artifact::GraphBuilder{};
    const int s = spec.input_size;
    std::uint32_t x = b_.add_tensor(s, s, 3, 0.0186f, -14);  // ImageNet-normalised range
    b_.set_input(x);
    const std::uint32_t k = spec.stem_kernel;
    x = conv(x, spec.stem_channels, k, 2, k / 2, true);
    // max-pool 3x3 s2 p1
    const auto t = b_.tensor(x);
    const std::uint32_t ph = artifact::window_output_size(t.dims[1], 1, 1, 3, 2);
    const std::uint32_t pw = artifact::window_output_size(t.dims[2], 1, 1, 3, 2);
    const std::uint32_t p = b_.add_tensor(ph, pw, t.dims[3], t.scale, t.zero_point);
    b_.max_pool2d(x, p, artifact::Window{3, 3, 2, 2, 1, 1, 1, 1});
    x = p;
    for (std::size_t stage = 0; stage < spec.widths.size(); ++stage) {
      for (int blk = 0; blk < spec.blocks_per_stage; ++blk) {
        const int stride = (stage > 0 && blk == 0) ? 2 : 1;
        x = basic_block(x, spec.widths[stage], stride);
      }
    }
    const auto last = b_.tensor(x);
    std::uint32_t g = b_.add_tensor(1, 1, last.dims[3], last.scale * 0.6f, -100);
    b_.global_avg_pool(x, g);
    if (spec.head_dim > 0) {
      const auto cin = b_.tensor(g).dims[3];
      const std::uint32_t e = b_.add_tensor(1, 1, spec.head_dim, 1.0f, 0);
      weighted(g, e, cin, spec.head_dim, false, nullptr);
      g = e;
    }
    b_.set_output(g);
    artifact::EncoderGraph graph;
    const std::string err = b_.finish(&graph);
    if (!err.empty()) std::abort();
    return graph;
  }

  Rng& rng() { return rng_; }

 private:
  std::uint32_t conv(std::uint32_t in, int cout, std::uint32_t k, std::uint32_t stride, std::uint32_t pad, bool relu) {
    const auto t = b_.tensor(in);
    const std::uint32_t oh = artifact::window_output_size(t.dims[1], pad, pad, k, stride);
    const std::uint32_t ow = artifact::window_output_size(t.dims[2], pad, pad, k, stride);
    const std::uint32_t out = b_.add_tensor(oh, ow, cout, 1.0f, relu ? -128 : static_cast<std::int32_t>(rng_.below(41)) - 20);
    artifact::Window w{k, k, stride, stride, pad, pad, pad, pad};
    weighted(in, out, k * k * t.dims[3], cout, relu, &w);
    return out;
  }

  // Adds a conv (win != nullptr) or fully connected op and sets the output scale.
  void weighted(std::uint32_t in, std::uint32_t out, std::uint32_t per_channel, int cout, bool relu, const artifact::Window* win) {
    std::vector<std::int8_t> w(static_cast<std::size_t>(cout) * per_channel);
    for (auto& v : w) v = static_cast<std::int8_t>(static_cast<int>(rng_.below(255)) - 127);
    std::vector<float> ws(cout);
    for (auto& v : ws) v = static_cast<float>(rng_.uniform(0.5, 1.5) * 1e-3);
    const float s_in = b_.tensor(in).scale;
    // acc deviation ~ sqrt(K) * 73 * 40 steps; aim for ~30 output steps at the median weight scale.
    const double m = 30.0 / (std::sqrt(static_cast<double>(per_channel)) * 73.0 * 40.0);
    const float s_out = static_cast<float>(s_in * 1e-3 / m);
    std::vector<std::int32_t> bias(cout);
    for (auto& v : bias) v = static_cast<std::int32_t>(rng_.normal(0.0, 20.0 / m));
    // Set the output tensor's scale now that it is known (add_tensor took a placeholder).
    set_scale(out, s_out);
    if (win) {
      b_.conv2d(in, out, *win, relu, w, bias, ws);
    } else {
      b_.fully_connected(in, out, relu, w, bias, ws);
    }
  }

  std::uint32_t basic_block(std::uint32_t in, int cout, int stride) {
    const auto cin = b_.tensor(in).dims[3];
    const std::uint32_t a = conv(in, cout, 3, stride, 1, true);
    const std::uint32_t c = conv(a, cout, 3, 1, 1, false);
    std::uint32_t skip = in;
    if (stride != 1 || static_cast<int>(cin) != cout) skip = conv(in, cout, 1, stride, 0, false);
    const auto tc = b_.tensor(c);
    const std::uint32_t out = b_.add_tensor(tc.dims[1], tc.dims[2], tc.dims[3], std::max(tc.scale, b_.tensor(skip).scale) * 1.3f, -128);
    b_.add(c, skip, out, true);
    return out;
  }

  void set_scale(std::uint32_t id, float scale) { b_.set_quantization(id, scale, b_.tensor(id).zero_point); }

  Rng rng_;
  artifact::GraphBuilder b_;
};

}  // namespace rapl::nn::testing
