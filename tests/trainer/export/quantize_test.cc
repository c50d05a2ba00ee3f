// Calibration and quantization of float graphs (trainer/export), checked by running the
// quantized graph on the firmware's int8 encoder against the float reference executor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numeric>
#include <random>

#include "firmware/nn/encoder.h"
#include "shared/stats/similarity.h"
#include "trainer/export/calibrate.h"
#include "trainer/export/quantize_graph.h"
#include "trainer/graph/float_executor.h"

namespace rapl::exporting {
namespace {

using stats::cosine_similarity;

std::vector<float> randn(std::size_t n, float stddev, std::mt19937& gen) {
  std::normal_distribution<float> d(0.0f, stddev);
  std::vector<float> v(n);
  for (float& x : v) x = d(gen);
  return v;
}

// A ResNet-like miniature: conv 3x3/2 + ReLU, max-pool 3x3/2, a residual block, GAP, FC.
graph::FloatGraph mini_resnet(std::uint32_t seed) {
  std::mt19937 gen(seed);
  graph::FloatGraph g;
  const std::uint32_t c = 8;
  g.input = g.add_tensor("image", 32, 32, 3);
  const std::uint32_t s1 = g.add_tensor("stem", 16, 16, c);
  const std::uint32_t p1 = g.add_tensor("pool", 8, 8, c);
  const std::uint32_t b1 = g.add_tensor("block.conv1", 8, 8, c);
  const std::uint32_t b2 = g.add_tensor("block.conv2", 8, 8, c);
  const std::uint32_t sum = g.add_tensor("block.add", 8, 8, c);
  const std::uint32_t gap = g.add_tensor("gap", 1, 1, c);
  auto conv = [&](std::uint32_t in, std::uint32_t out, std::uint32_t cin, std::uint32_t stride, bool relu) {
    graph::Op op;
    op.kind = graph::OpKind::kConv2D;
    op.name = g.tensors[out].name;
    op.input0 = in;
    op.output = out;
    op.window = {3, 3, stride, stride, 1, 1, 1, 1};
    op.relu = relu;
    op.weights = randn(static_cast<std::size_t>(c) * 9 * cin, std::sqrt(2.0f / (9.0f * cin)), gen);
    op.bias = randn(c, 0.1f, gen);
    g.ops.push_back(op);
  };
  conv(g.input, s1, 3, 2, true);
  graph::Op pool;
  pool.kind = graph::OpKind::kMaxPool2D;
  pool.name = "pool";
  pool.input0 = s1;
  pool.output = p1;
  pool.window = {3, 3, 2, 2, 1, 1, 1, 1};
  g.ops.push_back(pool);
  conv(p1, b1, c, 1, true);
  conv(b1, b2, c, 1, false);
  graph::Op add;
  add.kind = graph::OpKind::kAdd;
  add.name = "block.add";
  add.input0 = b2;
  add.input1 = p1;
  add.output = sum;
  add.relu = true;
  g.ops.push_back(add);
  graph::Op avg;
  avg.kind = graph::OpKind::kGlobalAvgPool;
  avg.name = "gap";
  avg.input0 = sum;
  avg.output = gap;
  g.ops.push_back(avg);
  g.output = gap;
  graph::append_fully_connected(&g, "head", 16, randn(16 * c, 0.5f, gen), randn(16, 0.1f, gen));
  return g;
}

// Smooth random images (what camera frames look like to a conv net, unlike white noise).
std::vector<float> smooth_image(const graph::FloatGraph& g, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const graph::Tensor& in = g.tensors[g.input];
  std::vector<float> img(in.elements());
  const float fx = u(gen) * 0.4f, fy = u(gen) * 0.4f, ph = u(gen) * 6.0f;
  for (std::uint32_t y = 0; y < in.h; ++y)
    for (std::uint32_t x = 0; x < in.w; ++x)
      for (std::uint32_t ch = 0; ch < in.c; ++ch)
        img[(y * in.w + x) * in.c + ch] = 0.5f + 0.4f * std::sin(fx * x + fy * y + ph + ch) + 0.05f * (u(gen) - 0.5f);
  return img;
}

struct Fidelity {
  double mean_cosine = 0, min_cosine = 1;
};

// Int8-vs-float cosine of `q` (quantized from `g`) over frame(0) .. frame(n - 1), on the
// firmware's reference kernels.
Fidelity int8_fidelity(const graph::FloatGraph& g, const artifact::EncoderGraph& q,
                       const std::function<std::vector<float>(int)>& frame, int n) {
  graph::FloatExecutor ex(g);
  nn::Int8Encoder enc;
  std::string err;
  EXPECT_EQ(enc.init(q, nn::Isa::kReference, &err), nn::EncoderStatus::kOk) << err;
  std::vector<float> out(enc.output_elements());
  Fidelity fid;
  double sum = 0;
  for (int f = 0; f < n; ++f) {
    const std::vector<float> img = frame(f);
    ex.run(img);
    EXPECT_EQ(enc.set_input_real(img), nn::EncoderStatus::kOk);
    EXPECT_EQ(enc.run(), nn::EncoderStatus::kOk);
    EXPECT_EQ(enc.output_real(out), nn::EncoderStatus::kOk);
    const double c = cosine_similarity(out, ex.output());
    sum += c;
    fid.min_cosine = std::min(fid.min_cosine, c);
  }
  fid.mean_cosine = sum / n;
  return fid;
}

Fidelity run_fidelity(CalibrationMethod method, double percentile) {
  const graph::FloatGraph g = mini_resnet(7);
  graph::FloatExecutor ex(g);
  RangeObserver obs(ex.graph(), 1);
  for (std::uint32_t f = 0; f < 64; ++f) {
    ex.run(smooth_image(g, f));
    for (std::uint32_t id = 0; id < g.tensors.size(); ++id)
      if (id != g.input) obs.observe(id, ex.tensor(id));
    obs.next_frame();
  }
  const artifact::EncoderGraph q = quantize_graph(g, obs.ranges(method, percentile));
  // Frames never seen by calibration.
  return int8_fidelity(g, q, [&](int f) { return smooth_image(g, 1000 + static_cast<std::uint32_t>(f)); }, 32);
}

TEST(QuantizeGraph, Int8EncoderFollowsTheFloatGraph) {
  for (auto [method, p] : {std::pair{CalibrationMethod::kMinMax, 100.0}, {CalibrationMethod::kPercentile, 99.99}}) {
    const Fidelity f = run_fidelity(method, p);
    std::printf("%s: int8 vs float cosine mean %.5f, min %.5f\n", to_string(method), f.mean_cosine, f.min_cosine);
    EXPECT_GT(f.mean_cosine, 0.995) << to_string(method);
    EXPECT_GT(f.min_cosine, 0.98) << to_string(method);
  }
}

// Input 4x4x16 -> global average pool -> FC to 8. Channel 15 is nearly dead: it fires once,
// faintly, in the calibration frames and never after, and its head weights are 200 where the
// others are about 0.5 (what folding a standardisation into the head does to such a feature).
graph::FloatGraph head_with_a_dead_input(std::mt19937& gen) {
  graph::FloatGraph g;
  g.input = g.add_tensor("image", 4, 4, 16);
  const std::uint32_t gap = g.add_tensor("gap", 1, 1, 16);
  graph::Op avg;
  avg.kind = graph::OpKind::kGlobalAvgPool;
  avg.name = "gap";
  avg.input0 = g.input;
  avg.output = gap;
  g.ops.push_back(avg);
  g.output = gap;
  std::vector<float> w = randn(8 * 16, 0.5f, gen);
  for (int r = 0; r < 8; ++r) w[static_cast<std::size_t>(r) * 16 + 15] = 200.0f;
  graph::append_fully_connected(&g, "head", 8, w, randn(8, 0.1f, gen));
  return g;
}

std::vector<float> live_image(std::mt19937& gen) {  // channels 0-14 in [0, 1], channel 15 zero
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> img(4 * 4 * 16, 0.0f);
  for (std::size_t i = 0; i < img.size(); ++i)
    if (i % 16 != 15) img[i] = u(gen);
  return img;
}

TEST(QuantizeGraph, ClippedHeadScalesKeepTheLiveWeights) {
  std::mt19937 gen(11);
  const graph::FloatGraph g = head_with_a_dead_input(gen);
  graph::FloatExecutor ex(g);
  RangeObserver obs(ex.graph(), 1);
  for (int f = 0; f < 64; ++f) {
    std::vector<float> img = live_image(gen);
    if (f == 0) img[15] = 0.01f;  // the dead channel's one faint firing
    ex.run(img);
    obs.observe_frame(ex);
  }
  const std::vector<Range> ranges = obs.ranges(CalibrationMethod::kMinMax, 100.0);
  const std::vector<std::vector<double>> ms = obs.fc_input_mean_squares();
  ASSERT_EQ(ms.size(), g.tensors.size());
  EXPECT_TRUE(ms[g.input].empty());  // only a fully connected op's input is kept
  ASSERT_EQ(ms[1].size(), 16u);
  EXPECT_NEAR(ms[1][15], std::pow(0.01 / 16, 2) / 64, 1e-12);
  const artifact::EncoderGraph plain = quantize_graph(g, ranges);  // max|w| / 127: a step of 1.57
  const artifact::EncoderGraph clipped = quantize_graph(g, ranges, ms);
  std::mt19937 a(5), b(5);  // the same new frames for both
  const double c_plain = int8_fidelity(g, plain, [&](int) { return live_image(a); }, 32).mean_cosine;
  const double c_clipped = int8_fidelity(g, clipped, [&](int) { return live_image(b); }, 32).mean_cosine;
  std::printf("head with a dead input: int8 vs float cosine %.5f at max|w| / 127, %.5f clipped\n", c_plain, c_clipped);
  EXPECT_LT(c_plain, 0.95);  // what the export did before: the live weights round to a few levels
  EXPECT_GT(c_clipped, 0.995);
  float stored = 0;
  std::memcpy(&stored, clipped.weights.data() + clipped.ops[1].weight_scales_offset, sizeof stored);
  EXPECT_LT(stored, 200.0f / 127.0f / 10.0f);  // row 0's scale is clipped well below max|w| / 127
  EXPECT_THROW(quantize_graph(g, ranges, std::vector<std::vector<double>>(1)), std::invalid_argument);
  std::vector<std::vector<double>> short_ms = ms;
  short_ms[1].resize(15);
  EXPECT_THROW(quantize_graph(g, ranges, short_ms), std::invalid_argument);
}

TEST(QuantizeGraph, ClippedHeadScalesDoNoHarmWithoutAnOutlier) {
  const graph::FloatGraph g = mini_resnet(7);
  graph::FloatExecutor ex(g);
  RangeObserver obs(ex.graph(), 1);
  for (std::uint32_t f = 0; f < 64; ++f) {
    ex.run(smooth_image(g, f));
    obs.observe_frame(ex);
  }
  const std::vector<Range> ranges = obs.ranges(CalibrationMethod::kMinMax, 100.0);
  const artifact::EncoderGraph plain = quantize_graph(g, ranges);
  const artifact::EncoderGraph clipped = quantize_graph(g, ranges, obs.fc_input_mean_squares());
  auto fidelity = [&](const artifact::EncoderGraph& q) {  // frames never seen by calibration
    return int8_fidelity(g, q, [&](int f) { return smooth_image(g, 1000 + static_cast<std::uint32_t>(f)); }, 32)
        .mean_cosine;
  };
  const double c_plain = fidelity(plain), c_clipped = fidelity(clipped);
  std::printf("mini resnet: int8 vs float cosine %.5f at max|w| / 127, %.5f clipped\n", c_plain, c_clipped);
  EXPECT_GT(c_clipped, c_plain - 1e-3);
}

TEST(QuantizeGraph, ConventionsOfTheArtifact) {
  const graph::FloatGraph g = mini_resnet(3);
  std::vector<Range> ranges(g.tensors.size(), Range{-1.0f, 3.0f});
  ranges[g.input] = input_range(g.preprocess);
  ranges[2] = Range{-5.0f, 5.0f};  // the max-pool output's own range, which must be ignored
  const artifact::EncoderGraph q = quantize_graph(g, ranges);
  ASSERT_EQ(q.ops.size(), g.ops.size());
  EXPECT_EQ(validate_graph(q), "");
  // (-1, 3): scale 4/255, zero point -128 + round(1 / (4/255)) = -64.
  EXPECT_FLOAT_EQ(q.tensors[1].scale, 4.0f / 255.0f);
  EXPECT_EQ(q.tensors[1].zero_point, -64);
  // The input [0, 1] -> scale 1/255, zero point -128.
  EXPECT_FLOAT_EQ(q.tensors[g.input].scale, 1.0f / 255.0f);
  EXPECT_EQ(q.tensors[g.input].zero_point, -128);
  // Max-pool output keeps the input's parameters even when its own range says otherwise.
  EXPECT_EQ(q.tensors[2].scale, q.tensors[1].scale);
  EXPECT_EQ(q.tensors[2].zero_point, q.tensors[1].zero_point);
  // Per-channel weight scales: max |w| / 127 of channel 0 of the stem.
  const auto& w = g.ops[0].weights;
  float amax = 0;
  for (std::size_t i = 0; i < 27; ++i) amax = std::max(amax, std::fabs(w[i]));
  float stored = 0;
  std::memcpy(&stored, q.weights.data() + q.ops[0].weight_scales_offset, sizeof stored);
  EXPECT_FLOAT_EQ(stored, amax / 127.0f);
}

TEST(QuantizeGraph, BadRangesAreNamed) {
  const graph::FloatGraph g = mini_resnet(3);
  std::vector<Range> ranges(g.tensors.size(), Range{0.0f, 1.0f});
  ranges[3] = Range{2.0f, 1.0f};
  try {
    quantize_graph(g, ranges);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("block.conv1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(quantize_graph(g, std::vector<Range>(2)), std::invalid_argument);
}

TEST(Calibration, MinMaxPercentileInputAndPool) {
  const graph::FloatGraph g = mini_resnet(5);
  RangeObserver obs(g, 9, 1000);
  std::vector<float> v(10000);
  std::iota(v.begin(), v.end(), 0.0f);  // 0 .. 9999
  for (std::uint32_t id = 1; id < g.tensors.size(); ++id) obs.observe(id, v);
  obs.next_frame();
  const auto mm = obs.ranges(CalibrationMethod::kMinMax, 99.0);
  EXPECT_EQ(mm[1].min, 0.0f);
  EXPECT_EQ(mm[1].max, 9999.0f);
  const auto pc = obs.ranges(CalibrationMethod::kPercentile, 99.0);
  // The reservoir sample of 1000 of 10000 values: its 1% / 99% quantiles near 100 / 9900.
  EXPECT_NEAR(pc[1].min, 100.0f, 150.0f);
  EXPECT_NEAR(pc[1].max, 9900.0f, 150.0f);
  EXPECT_LT(pc[1].max, 9999.0f);
  EXPECT_EQ(pc[2].max, pc[1].max);  // the max-pool output takes its input's range
  EXPECT_EQ(pc[g.input].min, 0.0f);  // the image's range follows from preprocessing
  EXPECT_EQ(pc[g.input].max, 1.0f);
  graph::Preprocess imagenet;
  imagenet.mean[0] = 0.485f, imagenet.mean[1] = 0.456f, imagenet.mean[2] = 0.406f;
  imagenet.stddev[0] = 0.229f, imagenet.stddev[1] = 0.224f, imagenet.stddev[2] = 0.225f;
  const Range r = input_range(imagenet);
  EXPECT_NEAR(r.min, -0.485f / 0.229f, 1e-5);
  EXPECT_NEAR(r.max, (1.0f - 0.406f) / 0.225f, 1e-5);
  std::vector<float> bad{1.0f, NAN};
  EXPECT_THROW(obs.observe(1, bad), std::runtime_error);
  RangeObserver empty(g, 1);
  EXPECT_THROW(empty.ranges(CalibrationMethod::kMinMax, 99.0), std::runtime_error);
  EXPECT_THROW(obs.ranges(CalibrationMethod::kPercentile, 20.0), std::invalid_argument);
  EXPECT_THROW(parse_calibration_method("entropy"), std::invalid_argument);
}

TEST(References, SymmetricPerFrame) {
  const std::vector<std::vector<float>> demos = {{1.0f, -2.0f, 0.5f, 0.0f, 4.0f, -1.0f}, {0.25f, 0.25f, -0.25f}};
  const artifact::ReferenceSet r = quantize_references(demos, 3);
  ASSERT_EQ(r.lengths, (std::vector<std::uint32_t>{2, 1}));
  ASSERT_EQ(r.scales.size(), 3u);
  EXPECT_FLOAT_EQ(r.scales[0], 2.0f / 127.0f);
  EXPECT_EQ(r.values[0], 64);  // round(1 / (2/127)) = round(63.5) = 64 (away from zero)
  EXPECT_EQ(r.values[1], -127);
  EXPECT_EQ(r.values[5], -32);  // -1 / (4/127) = -31.75
  EXPECT_EQ(r.values[8], -127);
  EXPECT_EQ(validate_references(r), "");
  try {
    quantize_references({{1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f}}, 3);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("demo 1 frame 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(quantize_references({{1.0f, 2.0f}}, 3), std::runtime_error);
  EXPECT_THROW(quantize_references({}, 3), std::runtime_error);
}

}  // namespace
}  // namespace rapl::exporting
