#pragma once
// A small hand-written ONNX model covering the importer's ops beyond the ResNet-18 fixture's
// (tests and the fuzz target's seed).
#include <random>
#include <string>
#include <vector>

#include "tests/trainer/graph/onnx_writer.h"

namespace rapl::graph::test_util {

namespace tu = test_util;

inline std::vector<float> random_values(std::size_t n, std::mt19937& gen, float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = d(gen);
  return v;
}

struct MiniOptions {
  bool identities = false;   // weights behind Identity nodes, as a raw torch.onnx.export writes them
  bool float_data = false;   // initializers in float_data instead of raw_data
  bool reshape = false;      // Reshape [1, -1] (shape from a Constant node) instead of Flatten
  bool symbolic_hw = false;
  bool fc2_trans_b0 = false; // fc2 weight stored [K, N] with transB=0 (OpenCV 4.6 cannot read that)
  int opset = 13;
};

// A small ResNet-like model: Conv (no bias) + BatchNormalization + Relu, MaxPool, a residual
// block with a projection shortcut (Conv with bias + BN), a strided Conv with a per-channel
// bias Add, a spatial Flatten into Gemm (transB=1) + Relu and a Gemm with transB=0.
// Input N x 3 x 18 x 22, output N x 7.
inline std::string mini_model(const MiniOptions& o, unsigned seed = 1) {
  tu::OnnxWriter w;
  std::mt19937 gen(seed);
  auto weight = [&](const std::string& name, std::vector<std::int64_t> dims, float scale) {
    std::size_t n = 1;
    for (auto d : dims) n *= static_cast<std::size_t>(d);
    const std::vector<float> v = random_values(n, gen, -scale, scale);
    if (o.identities) {
      w.initializer(name + ".raw", dims, v, !o.float_data);
      w.node("Identity", {name + ".raw"}, {name}, "Identity_" + name);
    } else {
      w.initializer(name, dims, v, !o.float_data);
    }
  };
  auto bn = [&](const std::string& p, std::int64_t c, const std::string& x, const std::string& y) {
    weight(p + ".weight", {c}, 0.5f);
    w.initializer(p + ".bias", {c}, random_values(static_cast<std::size_t>(c), gen, -0.2f, 0.2f));
    w.initializer(p + ".running_mean", {c}, random_values(static_cast<std::size_t>(c), gen, -0.3f, 0.3f));
    w.initializer(p + ".running_var", {c}, random_values(static_cast<std::size_t>(c), gen, 0.5f, 2.0f));
    w.node("BatchNormalization", {x, p + ".weight", p + ".bias", p + ".running_mean", p + ".running_var"}, {y},
           "/" + p + "/BatchNormalization", {tu::Attr::Float("epsilon", 1e-5f), tu::Attr::Float("momentum", 0.9f)});
  };
  using tu::Attr;
  const std::vector<std::int64_t> s1 = {1, 1}, s2 = {2, 2}, p1 = {1, 1, 1, 1}, p0 = {0, 0, 0, 0};
  w.input("input", {-1, 3, o.symbolic_hw ? -1 : 18, o.symbolic_hw ? -1 : 22});
  weight("conv0.weight", {8, 3, 3, 3}, 0.4f);
  w.node("Conv", {"input", "conv0.weight"}, {"c0"}, "/conv0/Conv",
         {Attr::Ints("dilations", s1), Attr::Int("group", 1), Attr::Ints("kernel_shape", {3, 3}),
          Attr::Ints("pads", p1), Attr::Ints("strides", s2)});
  bn("bn0", 8, "c0", "b0");
  w.node("Relu", {"b0"}, {"r0"}, "/relu0/Relu");
  w.node("MaxPool", {"r0"}, {"m0"}, "/maxpool/MaxPool",
         {Attr::Int("ceil_mode", 0), Attr::Ints("kernel_shape", {3, 3}), Attr::Ints("pads", p1), Attr::Ints("strides", s2)});
  weight("a.weight", {8, 8, 3, 3}, 0.3f);
  weight("a.bias", {8}, 0.2f);
  w.node("Conv", {"m0", "a.weight", "a.bias"}, {"ca"}, "/block/conv1/Conv",
         {Attr::Ints("kernel_shape", {3, 3}), Attr::Ints("pads", p1), Attr::Ints("strides", s1)});
  bn("bna", 8, "ca", "ba");
  w.node("Relu", {"ba"}, {"ra"}, "/block/relu/Relu");
  weight("b.weight", {8, 8, 3, 3}, 0.3f);
  w.node("Conv", {"ra", "b.weight"}, {"cb"}, "/block/conv2/Conv", {Attr::Ints("kernel_shape", {3, 3}), Attr::Ints("pads", p1)});
  bn("bnb", 8, "cb", "bb");
  weight("s.weight", {8, 8, 1, 1}, 0.5f);
  w.node("Conv", {"m0", "s.weight"}, {"cs"}, "/block/downsample/Conv", {Attr::Ints("kernel_shape", {1, 1}), Attr::Ints("pads", p0)});
  bn("bns", 8, "cs", "bs");
  w.node("Add", {"bb", "bs"}, {"sum"}, "/block/Add");
  w.node("Relu", {"sum"}, {"rs"}, "/block/relu_1/Relu");
  weight("c2.weight", {6, 8, 3, 3}, 0.3f);
  w.node("Conv", {"rs", "c2.weight"}, {"c2"}, "/conv2/Conv",
         {Attr::Ints("kernel_shape", {3, 3}), Attr::Ints("pads", p1), Attr::Ints("strides", s2)});
  w.constant("c2.shift", {1, 6, 1, 1}, random_values(6, gen, -0.5f, 0.5f));
  w.node("Add", {"c2", "c2.shift"}, {"c2b"}, "/conv2/Add");
  w.node("Relu", {"c2b"}, {"r2"}, "/relu2/Relu");  // 3 x 3 x 6 map
  if (o.reshape) {
    w.initializer_int64("flat.shape", {2}, {1, -1});
    w.node("Reshape", {"r2", "flat.shape"}, {"flat"}, "/Reshape");
  } else {
    w.node("Flatten", {"r2"}, {"flat"}, "/Flatten", {Attr::Int("axis", 1)});
  }
  weight("fc1.weight", {10, 54}, 0.3f);
  weight("fc1.bias", {10}, 0.2f);
  w.node("Gemm", {"flat", "fc1.weight", "fc1.bias"}, {"f1"}, "/fc1/Gemm",
         {Attr::Float("alpha", 1.0f), Attr::Float("beta", 1.0f), Attr::Int("transB", 1)});
  w.node("Relu", {"f1"}, {"rf1"}, "/fc1/Relu");
  const std::vector<float> fc2 = random_values(70, gen, -0.4f, 0.4f);  // [7][10]
  if (o.fc2_trans_b0) {
    std::vector<float> t(70);
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 10; ++j) t[j * 7 + i] = fc2[i * 10 + j];
    w.initializer("fc2.weight", {10, 7}, t);
  } else {
    w.initializer("fc2.weight", {7, 10}, fc2);
  }
  weight("fc2.bias", {7}, 0.2f);
  w.node("Gemm", {"rf1", "fc2.weight", "fc2.bias"}, {"out"}, "/fc2/Gemm",
         {tu::Attr::Int("transB", o.fc2_trans_b0 ? 0 : 1)});
  w.output("out", {-1, 7});
  return w.model(o.opset);
}

}  // namespace rapl::graph::test_util
