// The encoder executor: every ISA gives the bytes of a naive op-by-op run of the reference
// kernels with one buffer per tensor (so arena sharing cannot corrupt anything), on the
// small-resnet and ResNet-18 topologies; artifact -> encoder end to end; status codes.
#include "firmware/nn/encoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

#include "firmware/nn/reference/add.h"
#include "firmware/nn/reference/avg_pool.h"
#include "firmware/nn/reference/conv2d.h"
#include "firmware/nn/reference/max_pool.h"
#include "shared/quant/fixed_point.h"
#include "tests/firmware/nn/random_graph.h"

namespace rapl::nn {
namespace {

using artifact::EncoderGraph;
using artifact::OpRecord;
using artifact::OpType;
using artifact::TensorRecord;

// Independent executor: one std::vector per tensor, parameters derived here from the scales.
std::vector<std::int8_t> naive_run(const EncoderGraph& g, const std::vector<std::int8_t>& input) {
  std::vector<std::vector<std::int8_t>> t(g.tensors.size());
  for (std::size_t i = 0; i < g.tensors.size(); ++i) t[i].resize(artifact::element_count(g.tensors[i]));
  t[g.input_tensor] = input;
  for (const OpRecord& op : g.ops) {
    const TensorRecord& in = g.tensors[op.input0];
    const TensorRecord& out = g.tensors[op.output];
    const auto type = static_cast<OpType>(op.type);
    const std::int32_t act_min = op.activation == 1 ? std::max(-128, out.zero_point) : -128;
    if (type == OpType::kConv2D || type == OpType::kFullyConnected) {
      const int cout = static_cast<int>(out.dims[3]);
      ConvShape s;
      if (type == OpType::kConv2D) {
        s = ConvShape{int(in.dims[1]), int(in.dims[2]), int(in.dims[3]), int(out.dims[1]), int(out.dims[2]), cout,
                      int(op.kernel_h), int(op.kernel_w), int(op.stride_h), int(op.stride_w), int(op.pad_top),
                      int(op.pad_left), int(op.pad_bottom), int(op.pad_right)};
      } else {
        s.in_c = static_cast<int>(artifact::element_count(in));
        s.out_c = cout;
      }
      std::vector<std::int32_t> bias(cout), mult(cout), shift(cout);
      std::memcpy(bias.data(), g.weights.data() + op.bias_offset, 4 * cout);
      for (int c = 0; c < cout; ++c) {
        float sw;
        std::memcpy(&sw, g.weights.data() + op.weight_scales_offset + 4 * c, 4);
        const auto m = quant::quantize_multiplier(double(in.scale) * sw / out.scale);
        mult[c] = m.multiplier;
        shift[c] = m.shift;
      }
      const ConvQuant q{-in.zero_point, out.zero_point, act_min, 127, bias.data(), mult.data(), shift.data()};
      reference::conv2d(s, q, t[op.input0].data(), reinterpret_cast<const std::int8_t*>(g.weights.data() + op.weights_offset), t[op.output].data());
    } else if (type == OpType::kMaxPool2D) {
      reference::max_pool2d(PoolShape{int(in.dims[1]), int(in.dims[2]), int(in.dims[3]), int(out.dims[1]), int(out.dims[2]),
                                      int(op.kernel_h), int(op.kernel_w), int(op.stride_h), int(op.stride_w), int(op.pad_top), int(op.pad_left)},
                            t[op.input0].data(), t[op.output].data());
    } else if (type == OpType::kAdd) {
      const TensorRecord& in1 = g.tensors[op.input1];
      AddQuant q;
      q.input1_offset = -in.zero_point;
      q.input2_offset = -in1.zero_point;
      q.output_offset = out.zero_point;
      const double tm = 2.0 * std::max<double>(in.scale, in1.scale);
      const auto m1 = quant::quantize_multiplier(in.scale / tm), m2 = quant::quantize_multiplier(in1.scale / tm);
      const auto mo = quant::quantize_multiplier(tm / ((1 << 20) * double(out.scale)));
      q.input1_multiplier = m1.multiplier;
      q.input1_shift = m1.shift;
      q.input2_multiplier = m2.multiplier;
      q.input2_shift = m2.shift;
      q.output_multiplier = mo.multiplier;
      q.output_shift = mo.shift;
      q.act_min = act_min;
      reference::add(q, t[op.input0].data(), t[op.input1].data(), t[op.output].data(), static_cast<std::int64_t>(t[op.output].size()));
    } else {
      AvgPoolQuant q;
      q.hw = int(in.dims[1] * in.dims[2]);
      q.channels = int(in.dims[3]);
      q.input_offset = -in.zero_point;
      q.output_offset = out.zero_point;
      const auto m = quant::quantize_multiplier(double(in.scale) / (double(out.scale) * q.hw));
      q.multiplier = m.multiplier;
      q.shift = m.shift;
      reference::global_avg_pool(q, t[op.input0].data(), t[op.output].data());
    }
  }
  return t[g.output_tensor];
}

std::vector<std::int8_t> random_input(Rng& rng, std::size_t n) {
  std::vector<std::int8_t> v(n);
  for (auto& x : v) x = static_cast<std::int8_t>(std::clamp(rng.normal(-14.0, 50.0), -128.0, 127.0));
  return v;
}

void expect_all_isas_match_naive(const EncoderGraph& g, std::uint64_t seed, int frames) {
  Rng rng(seed);
  std::vector<Int8Encoder> encoders(available_isas().size());
  for (std::size_t i = 0; i < encoders.size(); ++i) {
    std::string err;
    ASSERT_EQ(encoders[i].init(g, available_isas()[i], &err), EncoderStatus::kOk) << err;
  }
  for (int f = 0; f < frames; ++f) {
    const auto input = random_input(rng, artifact::element_count(g.tensors[g.input_tensor]));
    const auto expected = naive_run(g, input);
    int distinct = 0;
    for (std::size_t i = 1; i < expected.size(); ++i) distinct += expected[i] != expected[0];
    EXPECT_GT(distinct, 0) << "degenerate output: the comparison would prove little";
    for (Int8Encoder& e : encoders) {
      std::copy(input.begin(), input.end(), e.input().begin());
      ASSERT_EQ(e.run(), EncoderStatus::kOk);
      ASSERT_TRUE(std::equal(expected.begin(), expected.end(), e.output().begin(), e.output().end()))
          << to_string(e.isa()) << " frame " << f;
    }
  }
}

TEST(Int8Encoder, SmallResnetEveryIsaMatchesTheNaiveReference) {
  testing::RandomGraphMaker maker(1);
  auto spec = testing::small_resnet_spec(64);
  spec.head_dim = 32;
  expect_all_isas_match_naive(maker.make(spec), 2, 3);
}

TEST(Int8Encoder, SmallResnetWideEveryIsaMatchesTheNaiveReference) {
  // Stages of 96 and 192 channels: a multiple of the kernels' 16-channel blocks, not of 64.
  testing::RandomGraphMaker maker(2);
  auto spec = testing::small_resnet_wide_spec(64);
  spec.head_dim = 32;
  expect_all_isas_match_naive(maker.make(spec), 2, 2);
}

TEST(Int8Encoder, Resnet18TopologyEveryIsaMatchesTheNaiveReference) {
  testing::RandomGraphMaker maker(3);
  expect_all_isas_match_naive(maker.make(testing::resnet18_spec(32)), 4, 1);
}

TEST(Int8Encoder, ArenaSharesActivationMemory) {
  testing::RandomGraphMaker maker(5);
  const EncoderGraph g = maker.make(testing::small_resnet_spec(112));
  Int8Encoder e;
  std::string err;
  ASSERT_EQ(e.init(g, Isa::kReference, &err), EncoderStatus::kOk) << err;
  std::size_t all_tensors = 0;
  for (const auto& t : g.tensors) all_tensors += artifact::element_count(t);
  EXPECT_LT(e.activation_bytes(), all_tensors);  // lifetimes overlap only partly
  EXPECT_GT(e.arena_bytes(), g.weights.size() / 2);
}

TEST(Int8Encoder, ArtifactToEncoderEndToEnd) {
  testing::RandomGraphMaker maker(6);
  auto spec = testing::small_resnet_spec(32);
  artifact::Artifact a;
  a.producer = {"encoder test", {1, 0, 0}};
  a.graph = maker.make(spec);
  a.input = artifact::InputSpecRecord{32, 32, 3, 0, 0, {0, 0}, 1.0f / 255, {0.485f, 0.456f, 0.406f, 0}, {0.229f, 0.224f, 0.225f, 1}};
  a.references.dim = 128;
  a.references.lengths = {2};
  a.references.scales = {0.1f, 0.2f};
  a.references.values.assign(256, 3);
  a.ot = artifact::OtParamsRecord{0.05, 1e-6, 100, 0, 64, 0};
  std::vector<std::uint8_t> bytes;
  std::string err;
  ASSERT_TRUE(artifact::write_artifact(a, &bytes, &err)) << err;
  artifact::Artifact b;
  const auto re = artifact::read_artifact(bytes, &b);
  ASSERT_TRUE(re.ok()) << re.message;
  Int8Encoder from_file, direct;
  ASSERT_EQ(from_file.init(b.graph, best_isa(), &err), EncoderStatus::kOk) << err;
  ASSERT_EQ(direct.init(a.graph, Isa::kReference, &err), EncoderStatus::kOk) << err;
  std::vector<float> real(32 * 32 * 3);
  Rng rng(9);
  for (auto& v : real) v = static_cast<float>(rng.normal(0.0, 1.0));
  ASSERT_EQ(from_file.set_input_real(real), EncoderStatus::kOk);
  ASSERT_EQ(direct.set_input_real(real), EncoderStatus::kOk);
  ASSERT_EQ(from_file.run(), EncoderStatus::kOk);
  ASSERT_EQ(direct.run(), EncoderStatus::kOk);
  std::vector<float> e1(128), e2(128);
  ASSERT_EQ(from_file.output_real(e1), EncoderStatus::kOk);
  ASSERT_EQ(direct.output_real(e2), EncoderStatus::kOk);
  EXPECT_EQ(e1, e2);
}

TEST(Int8Encoder, PixelTableEqualsQuantizingTheNormalisedFrame) {
  testing::RandomGraphMaker maker(8);
  const EncoderGraph g = maker.make(testing::small_resnet_spec(32));
  Int8Encoder a, b;
  std::string err;
  ASSERT_EQ(a.init(g, Isa::kReference, &err), EncoderStatus::kOk);
  ASSERT_EQ(b.init(g, Isa::kReference, &err), EncoderStatus::kOk);
  EXPECT_EQ(a.set_input_pixels(std::vector<std::uint8_t>(32 * 32 * 3)), EncoderStatus::kNotInitialized);  // no spec yet
  const artifact::InputSpecRecord spec{32, 32, 3, 0, 0, {0, 0}, 1.0f / 255, {0.485f, 0.456f, 0.406f, 0}, {0.229f, 0.224f, 0.225f, 1}};
  ASSERT_EQ(a.set_input_spec(spec), EncoderStatus::kOk);
  std::vector<std::uint8_t> pixels(32 * 32 * 3);
  Rng rng(10);
  for (auto& p : pixels) p = static_cast<std::uint8_t>(rng.below(256));
  pixels[0] = 0;
  pixels[1] = 255;
  std::vector<float> real(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const int c = static_cast<int>(i % 3);
    real[i] = (static_cast<float>(pixels[i]) * spec.pixel_scale - spec.mean[c]) / spec.stddev[c];
  }
  ASSERT_EQ(a.set_input_pixels(pixels), EncoderStatus::kOk);
  ASSERT_EQ(b.set_input_real(real), EncoderStatus::kOk);
  EXPECT_TRUE(std::equal(a.input().begin(), a.input().end(), b.input().begin(), b.input().end()));
  EXPECT_EQ(a.set_input_pixels(std::vector<std::uint8_t>(10)), EncoderStatus::kBadInput);
  artifact::InputSpecRecord wrong = spec;
  wrong.width_px = 31;
  EXPECT_EQ(a.set_input_spec(wrong), EncoderStatus::kBadInput);
}

TEST(Int8Encoder, StatusCodes) {
  Int8Encoder e;
  EXPECT_EQ(e.run(), EncoderStatus::kNotInitialized);
  EXPECT_TRUE(e.input().empty());
  std::vector<float> out(4);
  EXPECT_EQ(e.output_real(out), EncoderStatus::kNotInitialized);
  testing::RandomGraphMaker maker(7);
  EncoderGraph g = maker.make(testing::small_resnet_spec(32));
  std::string err;
  ASSERT_EQ(e.init(g, Isa::kReference, &err), EncoderStatus::kOk);
  std::vector<float> wrong(5);
  EXPECT_EQ(e.set_input_real(wrong), EncoderStatus::kBadInput);
  std::vector<float> nan(32 * 32 * 3, 0.0f);
  nan[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(e.set_input_real(nan), EncoderStatus::kBadInput);
  EXPECT_EQ(e.output_real(out), EncoderStatus::kBadInput);
  g.ops[1].input0 = 999;
  Int8Encoder bad;
  EXPECT_EQ(bad.init(g, Isa::kReference, &err), EncoderStatus::kInvalidGraph);
  EXPECT_NE(err.find("op 1"), std::string::npos) << err;
#if defined(__x86_64__)
  EXPECT_EQ(bad.init(maker.make(testing::small_resnet_spec(32)), Isa::kNeon, &err), EncoderStatus::kUnavailableIsa);
#endif
}

}  // namespace
}  // namespace rapl::nn
