// Trainer backbones as FloatGraphs (to_float_graph) and FloatGraphs as trainer backbones
// (make_graph_backbone, load_backbone_any), each checked against an independent forward pass.
#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <opencv2/dnn.hpp>

#include "tests/support/temp_dir.h"
#include "tests/trainer/graph/graph_test_util.h"
#include "trainer/graph/float_executor.h"
#include "trainer/graph/from_backbone.h"
#include "trainer/graph/graph_backbone.h"
#include "trainer/graph/onnx_import.h"
#include "trainer/learn/backbone.h"

namespace rapl::graph {
namespace {
namespace tu = test_util;

// Random BatchNorm statistics and affine parameters, so folding is really exercised.
void randomize_batch_norm(learn::Backbone& b, std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(static_cast<std::int64_t>(seed));
  for (auto& [name, t] : learn::named_tensors(b)) {
    auto ends = [&](const std::string& s) { return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0; };
    if (ends("running_mean")) t.copy_(torch::randn_like(t) * 0.2);
    else if (ends("running_var")) t.copy_(torch::rand_like(t) * 1.5 + 0.5);
    else if (t.dim() == 1 && ends("weight")) t.copy_(torch::rand_like(t) + 0.5);
    else if (t.dim() == 1 && ends("bias")) t.copy_(torch::randn_like(t) * 0.2);
  }
}

std::vector<float> row(const torch::Tensor& t, long i) {
  const torch::Tensor r = t[i].contiguous().to(torch::kFloat32);
  return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
}

std::vector<cv::Mat> frames(int n, int h, int w, unsigned seed) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i)
    out.push_back(i % 3 == 2 ? tu::noise_frame(h, w, seed + i) : tu::scene_frame(h, w, seed + i));
  return out;
}

class ToFloatGraph : public ::testing::TestWithParam<std::string> {};

TEST_P(ToFloatGraph, ExecutorMatchesTorchForward) {
  auto b = learn::make_backbone(GetParam(), 3);
  randomize_batch_norm(*b, 4);
  b->eval();
  const FloatGraph g = to_float_graph(*b);
  ASSERT_EQ(validate(g), "");
  EXPECT_EQ(g.tensors[g.input].h, 112u);
  EXPECT_EQ(g.tensors[g.output].elements(), static_cast<std::uint64_t>(b->feature_dim()));
  EXPECT_FLOAT_EQ(g.preprocess.mean[0], 0.0f);
  EXPECT_FLOAT_EQ(g.preprocess.stddev[0], 1.0f);
  EXPECT_FLOAT_EQ(g.preprocess.pixel_scale, 1.0f / 255.0f);
  const std::vector<cv::Mat> f = frames(4, 112, 112, 30);
  torch::NoGradGuard no_grad;
  const torch::Tensor want = b->forward(learn::frames_to_tensor(f));
  FloatExecutor ex(g);
  tu::Agreement worst;
  for (std::size_t i = 0; i < f.size(); ++i) {
    ex.run(preprocess_frame(g, f[i]));
    const tu::Agreement a = tu::agreement({ex.output().begin(), ex.output().end()}, row(want, static_cast<long>(i)));
    EXPECT_LT(a.rel_l2, 1e-4) << GetParam() << " frame " << i << ": " << a;
    worst.rel_l2 = std::max(worst.rel_l2, a.rel_l2);
    worst.max_rel = std::max(worst.max_rel, a.max_rel);
  }
  std::cout << "[ figures  ] " << GetParam() << " (random weights, random BN): FloatExecutor vs torch forward, worst rel L2 "
            << worst.rel_l2 << ", max abs / max |ref| " << worst.max_rel << "\n";

  // A graph backbone outputs a feature vector (what an ONNX import ends in); the grid readout's
  // graph ends in a 2 x 2 map, which only the export's head reads.
  if (b->readout_grid() != 1) {
    EXPECT_THROW(make_graph_backbone(g, "graph:" + GetParam()), std::invalid_argument);
    return;
  }
  // The graph as a torch backbone, batched, at the graph's size and at another one.
  auto gb = make_graph_backbone(g, "graph:" + GetParam());
  for (const auto& [h, w] : {std::pair{112, 112}, std::pair{96, 128}}) {
    const torch::Tensor x = learn::frames_to_tensor(frames(3, h, w, 50));
    const torch::Tensor ref = b->forward(x), got = gb->forward(x);
    ASSERT_EQ(got.sizes(), ref.sizes());
    const double rel = ((got - ref).norm() / ref.norm()).item<double>();
    EXPECT_LT(rel, 1e-5) << GetParam() << " at " << h << "x" << w;
  }
  EXPECT_EQ(gb->feature_dim(), b->feature_dim());
  // A graph backbone gives its graph back.
  const FloatGraph back = to_float_graph(*gb);
  EXPECT_EQ(back.ops.size(), g.ops.size());
  EXPECT_THROW(to_float_graph(*gb, 64, 64), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Topologies, ToFloatGraph, ::testing::Values("small-resnet", "small-resnet-grid2", "small-resnet-wide", "resnet18"));

TEST(ToFloatGraphOptions, GridReadoutIsAnAveragingConvolutionOnADivisibleMap) {
  auto b = learn::make_backbone("small-resnet-grid2", 1);
  const FloatGraph g = to_float_graph(*b);
  const Op& pool = g.ops.back();
  EXPECT_EQ(pool.kind, OpKind::kConv2D);
  EXPECT_EQ(pool.window.kernel_h, 2u);
  EXPECT_EQ(pool.window.stride_w, 2u);
  EXPECT_EQ(g.tensors[g.output].h, 2u);
  EXPECT_EQ(g.tensors[g.output].c, 128u);
  // 128 x 80: the last map is 4 x 3, which has no 2 x 2 grid of equal cells.
  try {
    (void)to_float_graph(*b, 128, 80);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not divisible into a 2x2 grid"), std::string::npos) << e.what();
  }
}

TEST(ToFloatGraphOptions, OtherSizesAndUnknownTopology) {
  auto b = learn::make_backbone("small-resnet", 1);
  const FloatGraph g = to_float_graph(*b, 64, 80);
  EXPECT_EQ(g.tensors[g.input].h, 64u);
  EXPECT_EQ(g.tensors[g.input].w, 80u);
  struct Odd : learn::Backbone {
    torch::Tensor forward(torch::Tensor x) override { return x; }
    std::string topology() const override { return "odd"; }
    int feature_dim() const override { return 1; }
  } odd;
  EXPECT_THROW(to_float_graph(odd), std::invalid_argument);
}

// Paths the trainer backbones do not take: asymmetric padding (explicit torch pads), a fully
// connected op on a spatial map (H, W, C flattening), BGR input with mean/stddev.
TEST(GraphBackbone, AsymmetricPaddingSpatialFcAndBgrMatchExecutor) {
  std::mt19937 gen(9);
  std::normal_distribution<float> d(0.0f, 0.3f);
  auto values = [&](std::size_t n) {
    std::vector<float> v(n);
    for (float& x : v) x = d(gen);
    return v;
  };
  FloatGraph g;
  g.preprocess.rgb = false;
  g.preprocess.pixel_scale = 1.0f / 128;
  g.preprocess.mean[0] = 0.9f;
  g.preprocess.mean[2] = 1.1f;
  g.preprocess.stddev[1] = 0.5f;
  g.input = g.add_tensor("in", 9, 11, 3);
  Op conv;
  conv.name = "conv";
  conv.input0 = g.input;
  conv.window = {3, 3, 2, 2, 0, 1, 2, 0};  // top 0, left 1, bottom 2, right 0
  conv.relu = true;
  conv.output = g.add_tensor("c", artifact::window_output_size(9, 0, 2, 3, 2), artifact::window_output_size(11, 1, 0, 3, 2), 5);
  conv.weights = values(5 * 3 * 3 * 3);
  conv.bias = values(5);
  g.ops.push_back(conv);
  Op pool;
  pool.kind = OpKind::kMaxPool2D;
  pool.name = "pool";
  pool.input0 = conv.output;
  pool.window = {3, 2, 1, 2, 2, 0, 0, 1};
  const Tensor tc = g.tensors[conv.output];
  pool.output = g.add_tensor("p", artifact::window_output_size(tc.h, 2, 0, 3, 1), artifact::window_output_size(tc.w, 0, 1, 2, 2), 5);
  g.ops.push_back(pool);
  g.output = pool.output;
  const std::uint64_t k = g.tensors[pool.output].elements();
  append_fully_connected(&g, "fc1", 6, values(6 * k), values(6));
  g.ops.back().relu = true;
  append_fully_connected(&g, "fc2", 4, values(24), values(4));
  ASSERT_EQ(validate(g), "") << to_string(g);
  auto b = make_graph_backbone(g, "graph:odd");
  FloatExecutor ex(g);
  const std::vector<cv::Mat> f = frames(3, 9, 11, 90);
  torch::NoGradGuard no_grad;
  const torch::Tensor got = b->forward(learn::frames_to_tensor(f));
  for (std::size_t i = 0; i < f.size(); ++i) {
    ex.run(preprocess_frame(g, f[i]));
    const tu::Agreement a = tu::agreement(row(got, static_cast<long>(i)), {ex.output().begin(), ex.output().end()});
    EXPECT_LT(a.rel_l2, 1e-5) << "frame " << i << ": " << a;
  }
  // The spatial FC fixes the input size.
  EXPECT_THROW(b->forward(torch::rand({1, 3, 12, 11})), std::invalid_argument);
}

TEST(GraphBackbone, OnnxFixtureMatchesExecutorAndOpenCvDnn) {
  ASSERT_TRUE(std::filesystem::exists(tu::resnet18_fixture()));
  auto b = load_backbone_any(tu::resnet18_fixture());
  EXPECT_EQ(b->topology(), "onnx:resnet18-features");
  EXPECT_EQ(b->feature_dim(), 512);
  ASSERT_NE(graph_of(*b), nullptr);
  const FloatGraph& g = *graph_of(*b);
  FloatExecutor ex(g);
  cv::dnn::Net net = cv::dnn::readNetFromONNX(tu::resnet18_fixture().string());
  const std::vector<cv::Mat> f = frames(4, 112, 112, 70);
  const torch::Tensor feats = learn::extract_features(*b, f, 2);  // the trainer's path, in batches
  ASSERT_EQ(feats.sizes(), (std::vector<long>{4, 512}));
  tu::Agreement worst_exec, worst_cv;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const std::vector<float> x = preprocess_frame(g, f[i]);
    ex.run(x);
    net.setInput(tu::nchw_blob(x, 112, 112, 3));
    const cv::Mat out = net.forward();
    const std::vector<float> ref(out.ptr<float>(), out.ptr<float>() + out.total());
    const std::vector<float> got = row(feats, static_cast<long>(i));
    const tu::Agreement a = tu::agreement(got, {ex.output().begin(), ex.output().end()});
    const tu::Agreement c = tu::agreement(got, ref);
    EXPECT_LT(a.rel_l2, 1e-4) << a;
    EXPECT_LT(c.rel_l2, 1e-4) << c;
    worst_exec.rel_l2 = std::max(worst_exec.rel_l2, a.rel_l2);
    worst_cv.rel_l2 = std::max(worst_cv.rel_l2, c.rel_l2);
  }
  std::cout << "[ figures  ] ResNet-18 fixture as a graph backbone (torch ops): worst rel L2 vs FloatExecutor "
            << worst_exec.rel_l2 << ", vs OpenCV DNN " << worst_cv.rel_l2 << "\n";
}

TEST(GraphBackbone, DigestFollowsWeightsNormalisationAndStructure) {
  auto b = learn::make_backbone("small-resnet", 2);
  const FloatGraph g = to_float_graph(*b);
  const std::uint64_t d = learn::weights_digest(*make_graph_backbone(g, "graph:x"));
  EXPECT_EQ(learn::weights_digest(*make_graph_backbone(g, "graph:x")), d);
  EXPECT_NE(learn::weights_digest(*make_graph_backbone(g, "graph:y")), d);
  FloatGraph w = g;
  w.ops[3].weights[7] += 1e-3f;
  EXPECT_NE(learn::weights_digest(*make_graph_backbone(w, "graph:x")), d);
  FloatGraph p = g;
  p.preprocess.mean[2] = 0.1f;
  EXPECT_NE(learn::weights_digest(*make_graph_backbone(p, "graph:x")), d);
  FloatGraph bgr = g;
  bgr.preprocess.rgb = false;
  EXPECT_NE(learn::weights_digest(*make_graph_backbone(bgr, "graph:x")), d);
  FloatGraph r = g;
  r.ops[0].relu = false;
  EXPECT_NE(learn::weights_digest(*make_graph_backbone(r, "graph:x")), d);
  EXPECT_NE(learn::weights_digest(*b), d);
}

TEST(GraphBackbone, HasNoLastStageToTrain) {
  auto g = make_graph_backbone(to_float_graph(*learn::make_backbone("small-resnet", 2)), "graph:x");
  try {
    g->forward_to_last_stage(torch::zeros({1, 3, 112, 112}));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("backbone graph:x has no last stage to train"), std::string::npos) << e.what();
  }
  EXPECT_THROW(learn::copy_last_stage(*g), std::invalid_argument);
}

TEST(GraphBackbone, LoadBackboneAnyDispatchesOnTheExtension) {
  testing_support::TempDir tmp;
  auto b = learn::make_backbone("small-resnet", 5);
  learn::save_backbone(*b, tmp / "bb.pt");
  auto loaded = load_backbone_any(tmp / "bb.pt");
  EXPECT_EQ(loaded->topology(), "small-resnet");
  EXPECT_EQ(graph_of(*loaded), nullptr);
  EXPECT_EQ(learn::weights_digest(*loaded), learn::weights_digest(*b));
  try {
    load_backbone_any(tmp / "missing.ONNX");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.ONNX: no such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_backbone_any(tmp / "missing.pt"), std::runtime_error);
  FloatGraph map_output = to_float_graph(*b);
  map_output.output = map_output.ops[0].output;  // a feature map, not a vector
  EXPECT_THROW(make_graph_backbone(map_output), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::graph
