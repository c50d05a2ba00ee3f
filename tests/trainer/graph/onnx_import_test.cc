// ONNX import: the ResNet-18 fixture and small hand-written models against OpenCV DNN (the
// independent float reference), op coverage beyond the fixture, and refusal of bad files.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <opencv2/dnn.hpp>

#include "tests/trainer/graph/graph_test_util.h"
#include "tests/trainer/graph/mini_model.h"
#include "tests/trainer/graph/onnx_writer.h"
#include "trainer/graph/float_executor.h"
#include "trainer/graph/onnx_import.h"
#include "trainer/graph/protobuf_wire.h"

namespace rapl::graph {
namespace {
namespace tu = test_util;
namespace fs = std::filesystem;

// Bound on the disagreement with OpenCV DNN (both float32; stated in docs/onnx.md).
constexpr double kRelL2Bound = 1e-4;

const std::string& fixture_bytes() {
  static const std::string bytes = [] {
    std::ifstream in(tu::resnet18_fixture(), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  return bytes;
}

std::vector<float> opencv_forward(cv::dnn::Net& net, std::span<const float> hwc, const Tensor& in) {
  net.setInput(tu::nchw_blob(hwc, static_cast<int>(in.h), static_cast<int>(in.w), static_cast<int>(in.c)));
  const cv::Mat out = net.forward();
  return std::vector<float>(out.ptr<float>(), out.ptr<float>() + out.total());
}

cv::dnn::Net opencv_net(const std::string& bytes) {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

std::string error_of(const std::string& bytes, const OnnxImportOptions& o = {}) {
  try {
    import_onnx_bytes(bytes, "mem.onnx", o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(OnnxImport, ResNet18FixtureStructure) {
  ASSERT_TRUE(fs::exists(tu::resnet18_fixture())) << tu::resnet18_fixture() << " missing (../shared beside the repo)";
  const FloatGraph g = import_onnx(tu::resnet18_fixture());
  EXPECT_EQ(validate(g), "");
  const Tensor& in = g.tensors[g.input];
  EXPECT_EQ(in.h, 112u);
  EXPECT_EQ(in.w, 112u);
  EXPECT_EQ(in.c, 3u);
  EXPECT_EQ(g.tensors[g.output].c, 512u);
  EXPECT_EQ(g.tensors[g.output].name, "features");
  int convs = 0, pools = 0, adds = 0, gaps = 0, relus = 0;
  std::size_t params = 0;
  for (const Op& op : g.ops) {
    params += op.weights.size() + op.bias.size();
    convs += op.kind == OpKind::kConv2D;
    pools += op.kind == OpKind::kMaxPool2D;
    adds += op.kind == OpKind::kAdd;
    gaps += op.kind == OpKind::kGlobalAvgPool;
    relus += op.relu;
  }
  EXPECT_EQ(convs, 20);  // stem + 8 blocks x 2 + 3 downsamples
  EXPECT_EQ(pools, 1);
  EXPECT_EQ(adds, 8);
  EXPECT_EQ(gaps, 1);
  EXPECT_EQ(relus, 1 + 8 + 8);
  // torchvision's 11 176 512 minus the 2 x 4800 BatchNorm parameters, plus 4800 folded biases.
  EXPECT_EQ(params, 11171712u);
  const Op& stem = g.ops[0];
  EXPECT_EQ(stem.window.kernel_h, 7u);
  EXPECT_EQ(stem.window.stride_h, 2u);
  EXPECT_EQ(stem.window.pad_top, 3u);
  EXPECT_EQ(g.tensors[stem.output].h, 56u);
  EXPECT_EQ(g.tensors[g.ops[1].output].h, 28u);
  const Preprocess p = imagenet_preprocess();
  EXPECT_FLOAT_EQ(g.preprocess.mean[0], p.mean[0]);
  EXPECT_FLOAT_EQ(g.preprocess.stddev[2], p.stddev[2]);
  EXPECT_TRUE(g.preprocess.rgb);
  const std::string listing = to_string(g);
  EXPECT_NE(listing.find("Conv2D"), std::string::npos);
  EXPECT_NE(listing.find("k7x7 s2x2 p3,3,3,3 +relu"), std::string::npos) << listing;
}

TEST(OnnxImport, ResNet18MatchesOpenCvDnn) {
  ASSERT_TRUE(fs::exists(tu::resnet18_fixture()));
  FloatExecutor ex(import_onnx(tu::resnet18_fixture()));
  cv::dnn::Net net = opencv_net(fixture_bytes());
  const Tensor& in = ex.graph().tensors[ex.graph().input];
  std::vector<std::pair<std::string, std::vector<float>>> inputs;
  for (unsigned s = 0; s < 3; ++s)
    inputs.emplace_back("scene " + std::to_string(s), preprocess_frame(ex.graph(), tu::scene_frame(112, 112, 11 + s)));
  inputs.emplace_back("scene 160x120 resized", preprocess_frame(ex.graph(), tu::scene_frame(120, 160, 7)));
  for (unsigned s = 0; s < 2; ++s)
    inputs.emplace_back("noise " + std::to_string(s), preprocess_frame(ex.graph(), tu::noise_frame(112, 112, 21 + s)));
  inputs.emplace_back("normal", tu::random_input(in.elements(), 5));
  tu::Agreement worst;
  std::vector<float> first;
  for (const auto& [name, x] : inputs) {
    ex.run(x);
    const std::vector<float> ours(ex.output().begin(), ex.output().end());
    const std::vector<float> ref = opencv_forward(net, x, in);
    ASSERT_EQ(ref.size(), ours.size());
    const tu::Agreement a = tu::agreement(ours, ref);
    EXPECT_LT(a.rel_l2, kRelL2Bound) << name << ": " << a;
    EXPECT_LT(a.max_rel, kRelL2Bound) << name << ": " << a;
    worst.rel_l2 = std::max(worst.rel_l2, a.rel_l2);
    worst.max_abs = std::max(worst.max_abs, a.max_abs);
    worst.max_rel = std::max(worst.max_rel, a.max_rel);
    if (first.empty()) first = ref;
    else EXPECT_GT(tu::agreement(ref, first).rel_l2, 1e-3) << name << ": features do not depend on the image";
  }
  std::cout << "[ figures  ] ResNet-18 fixture, FloatExecutor vs OpenCV DNN over " << inputs.size()
            << " inputs, worst: " << worst << "\n";
}

// The executor's speed is measured in tests/bench/graph (graph_float_bench), not asserted here.

// ---- small hand-written models ------------------------------------------------------------------

using tu::mini_model;
using tu::MiniOptions;
using tu::random_values;

TEST(OnnxImport, MiniModelWithBatchNormAndGemmMatchesOpenCvDnn) {
  const std::string bytes = mini_model({});
  FloatExecutor ex(import_onnx_bytes(bytes, "mini.onnx"));
  EXPECT_EQ(ex.graph().ops.size(), 9u) << to_string(ex.graph());  // 5 conv, pool, add, 2 fc
  cv::dnn::Net net = opencv_net(bytes);
  const Tensor& in = ex.graph().tensors[ex.graph().input];
  tu::Agreement worst;
  for (unsigned s = 0; s < 4; ++s) {
    const std::vector<float> x = tu::random_input(in.elements(), 100 + s);
    ex.run(x);
    const std::vector<float> ref = opencv_forward(net, x, in);
    ASSERT_EQ(ref.size(), 7u);
    const tu::Agreement a = tu::agreement({ex.output().begin(), ex.output().end()}, ref);
    EXPECT_LT(a.rel_l2, kRelL2Bound) << a;
    worst.rel_l2 = std::max(worst.rel_l2, a.rel_l2);
  }
  std::cout << "[ figures  ] mini model (BN, bias Add, spatial Flatten, Gemm), vs OpenCV DNN: worst rel L2 "
            << worst.rel_l2 << "\n";
}

TEST(OnnxImport, IdentityFloatDataReshapeAndConstantGiveTheSameGraph) {
  const FloatGraph plain = import_onnx_bytes(mini_model({}), "plain.onnx");
  MiniOptions o;
  o.identities = true;
  o.float_data = true;
  o.reshape = true;
  o.fc2_trans_b0 = true;
  o.opset = 17;
  const FloatGraph other = import_onnx_bytes(mini_model(o), "other.onnx");
  ASSERT_EQ(plain.ops.size(), other.ops.size());
  for (std::size_t i = 0; i < plain.ops.size(); ++i) {
    EXPECT_EQ(plain.ops[i].kind, other.ops[i].kind);
    EXPECT_EQ(plain.ops[i].relu, other.ops[i].relu) << i;
    EXPECT_EQ(plain.ops[i].weights, other.ops[i].weights) << i;
    EXPECT_EQ(plain.ops[i].bias, other.ops[i].bias) << i;
  }
}

TEST(OnnxImport, SymbolicSizeNeedsOptionsAndPreprocessIsOverridable) {
  MiniOptions o;
  o.symbolic_hw = true;
  const std::string bytes = mini_model(o);
  EXPECT_NE(error_of(bytes).find("symbolic height"), std::string::npos) << error_of(bytes);
  OnnxImportOptions opt;
  opt.input_h = 18;
  opt.input_w = 22;
  Preprocess p;
  p.rgb = false;
  p.mean[1] = 0.5f;
  opt.preprocess = p;
  const FloatGraph g = import_onnx_bytes(bytes, "sym.onnx", opt);
  EXPECT_EQ(g.tensors[g.input].h, 18u);
  EXPECT_FALSE(g.preprocess.rgb);
  EXPECT_FLOAT_EQ(g.preprocess.mean[1], 0.5f);
  opt.input_h = 26;  // the spatial Flatten + Gemm fixes the size
  EXPECT_NE(error_of(bytes, opt).find("/fc1/Gemm"), std::string::npos) << error_of(bytes, opt);
}

// auto_pad SAME_UPPER / SAME_LOWER (ONNX: the odd pixel of padding goes at the end for UPPER, at
// the beginning for LOWER, as onnxruntime does), a 5x3 kernel, asymmetric explicit pads, Gemm
// alpha and beta, a scalar Gemm C. OpenCV 4.6 pads SAME_LOWER like SAME_UPPER, ignores Gemm's
// alpha and beta and cannot read a scalar C, so it runs the equivalent model with explicit pads
// and alpha = beta = 1; the rest is checked on the imported weights.
std::string same_pad_model(const std::string& auto_pad, const std::vector<std::int64_t>& pads, bool scalar_c = false,
                           float alpha = 1.0f, float beta = 1.0f) {
  tu::OnnxWriter w;
  std::mt19937 gen(8);
  w.input("x", {1, 3, 10, 13});
  w.initializer("w", {4, 3, 5, 3}, random_values(180, gen, -1, 1));
  w.initializer("b", {4}, random_values(4, gen, -1, 1));
  std::vector<tu::Attr> attrs = {tu::Attr::Ints("strides", {2, 2}), tu::Attr::Ints("kernel_shape", {5, 3})};
  if (!auto_pad.empty()) attrs.push_back(tu::Attr::Str("auto_pad", auto_pad));
  else attrs.push_back(tu::Attr::Ints("pads", pads));
  w.node("Conv", {"x", "w", "b"}, {"c"}, "same_conv", attrs);
  w.node("Relu", {"c"}, {"r"}, "relu");
  w.node("GlobalAveragePool", {"r"}, {"g"}, "gap");
  w.node("Flatten", {"g"}, {"f"}, "flatten");
  w.initializer("fw", {3, 4}, random_values(12, gen, -1, 1));
  if (scalar_c) w.initializer("fb", {1}, {0.25f});
  else w.initializer("fb", {3}, {0.25f, -1.0f, 0.5f});
  w.node("Gemm", {"f", "fw", "fb"}, {"y"}, "gemm",
         {tu::Attr::Float("alpha", alpha), tu::Attr::Float("beta", beta), tu::Attr::Int("transB", 1)});
  w.output("y", {1, 3});
  return w.model(13);
}

TEST(OnnxImport, AutoPadAsymmetricPadsAndGemmScaling) {
  // 10 rows, stride 2, kernel 5: 5 output rows, 3 rows of padding; 13 columns, kernel 3: 2.
  for (const auto& [mode, pads] : {std::pair<std::string, std::vector<std::int64_t>>{"SAME_UPPER", {1, 1, 2, 1}},
                                   {"SAME_LOWER", {2, 1, 1, 1}}}) {
    FloatExecutor ex(import_onnx_bytes(same_pad_model(mode, {}), "same.onnx"));
    const Op& conv = ex.graph().ops[0];
    EXPECT_EQ(ex.graph().tensors[conv.output].h, 5u);
    EXPECT_EQ(ex.graph().tensors[conv.output].w, 7u);
    EXPECT_EQ((std::vector<std::int64_t>{conv.window.pad_top, conv.window.pad_left, conv.window.pad_bottom,
                                         conv.window.pad_right}),
              pads)
        << mode;
    cv::dnn::Net net = opencv_net(same_pad_model("", pads));
    const Tensor& in = ex.graph().tensors[ex.graph().input];
    for (unsigned s = 0; s < 2; ++s) {
      const std::vector<float> x = tu::random_input(in.elements(), 40 + s);
      ex.run(x);
      const tu::Agreement a = tu::agreement({ex.output().begin(), ex.output().end()}, opencv_forward(net, x, in));
      EXPECT_LT(a.rel_l2, kRelL2Bound) << mode << ": " << a;
    }
  }
  const FloatGraph plain = import_onnx_bytes(same_pad_model("SAME_UPPER", {}), "plain.onnx");
  const FloatGraph scaled = import_onnx_bytes(same_pad_model("SAME_UPPER", {}, false, 0.5f, 2.0f), "scaled.onnx");
  ASSERT_EQ(scaled.ops.back().weights.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(scaled.ops.back().weights[i], 0.5f * plain.ops.back().weights[i]);
  EXPECT_EQ(plain.ops.back().bias, (std::vector<float>{0.25f, -1.0f, 0.5f}));
  EXPECT_EQ(scaled.ops.back().bias, (std::vector<float>{0.5f, -2.0f, 1.0f}));
  const FloatGraph scalar = import_onnx_bytes(same_pad_model("SAME_UPPER", {}, true, 1.0f, 2.0f), "scalar.onnx");
  EXPECT_EQ(scalar.ops.back().bias, (std::vector<float>{0.5f, 0.5f, 0.5f}));
}

// ---- refusals -----------------------------------------------------------------------------------

// input -> Conv -> <op under test> -> GlobalAveragePool -> output
std::string one_op_model(const std::string& op, const std::vector<tu::Attr>& conv_attrs = {}, int opset = 13,
                         int cin = 3) {
  tu::OnnxWriter w;
  std::mt19937 gen(3);
  w.input("x", {1, 3, 8, 8});
  w.initializer("w", {4, cin, 3, 3}, random_values(static_cast<std::size_t>(36 * cin), gen, -1, 1));
  std::vector<tu::Attr> attrs = {tu::Attr::Ints("pads", {1, 1, 1, 1})};
  attrs.insert(attrs.end(), conv_attrs.begin(), conv_attrs.end());
  w.node("Conv", {"x", "w"}, {"c"}, "conv", attrs);
  std::string last = "c";
  if (op == "Sigmoid") {
    w.node("Sigmoid", {"c"}, {"s"}, "head/sigmoid");
    last = "s";
  } else if (op == "ReluAfterPool") {
    w.node("MaxPool", {"c"}, {"p"}, "pool", {tu::Attr::Ints("kernel_shape", {2, 2}), tu::Attr::Ints("strides", {2, 2})});
    w.node("Relu", {"p"}, {"r"}, "late_relu");
    last = "r";
  } else if (op == "BnAfterAdd") {
    w.node("Add", {"c", "c"}, {"a"}, "double");
    for (const char* n : {"g", "b", "m", "v"}) w.initializer(n, {4}, {1, 1, 1, 1});
    w.node("BatchNormalization", {"a", "g", "b", "m", "v"}, {"n"}, "bn_after_add");
    last = "n";
  } else if (op == "CeilPool") {
    w.node("MaxPool", {"c"}, {"p"}, "ceil_pool", {tu::Attr::Ints("kernel_shape", {3, 3}), tu::Attr::Int("ceil_mode", 1)});
    last = "p";
  } else if (op == "UnknownAttr") {
    w.node("Relu", {"c"}, {"r"}, "odd_relu", {tu::Attr::Int("alpha_beta", 1)});
    last = "r";
  }
  w.node("GlobalAveragePool", {last}, {"gap"}, "gap");
  w.node("Flatten", {"gap"}, {"y"}, "flatten");
  w.output("y", {1, 4});
  return w.model(opset);
}

TEST(OnnxImport, RefusesUnsupportedOpsNamingTheNode) {
  EXPECT_EQ(error_of(one_op_model("")), "");
  std::string e = error_of(one_op_model("Sigmoid"));
  EXPECT_NE(e.find("mem.onnx: node 'head/sigmoid' (Sigmoid): unsupported op"), std::string::npos) << e;
  e = error_of(one_op_model("", {tu::Attr::Int("group", 3)}, 13, 1));
  EXPECT_NE(e.find("node 'conv' (Conv): group=3 unsupported"), std::string::npos) << e;
  e = error_of(one_op_model("", {tu::Attr::Ints("dilations", {2, 2})}));
  EXPECT_NE(e.find("node 'conv' (Conv): dilations"), std::string::npos) << e;
  e = error_of(one_op_model("ReluAfterPool"));
  EXPECT_NE(e.find("node 'late_relu' (Relu)"), std::string::npos) << e;
  EXPECT_NE(e.find("MaxPool2D 'pool'"), std::string::npos) << e;
  e = error_of(one_op_model("BnAfterAdd"));
  EXPECT_NE(e.find("node 'bn_after_add' (BatchNormalization)"), std::string::npos) << e;
  e = error_of(one_op_model("CeilPool"));
  EXPECT_NE(e.find("node 'ceil_pool' (MaxPool): ceil_mode=1 unsupported"), std::string::npos) << e;
  e = error_of(one_op_model("UnknownAttr"));
  EXPECT_NE(e.find("node 'odd_relu' (Relu): attribute 'alpha_beta' unsupported"), std::string::npos) << e;
  e = error_of(one_op_model("", {}, 30));
  EXPECT_NE(e.find("opset 30 unsupported"), std::string::npos) << e;
}

TEST(OnnxImport, RefusesMissingAndNonOnnxFiles) {
  const fs::path missing = fs::path(RAPL_BINARY_DIR) / "no-such-model.onnx";
  try {
    import_onnx(missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_NE(error_of(""), "");
  EXPECT_NE(error_of("this is not a protobuf file at all, just text\n").find("mem.onnx: "), std::string::npos);
  EXPECT_NE(error_of(std::string(64, '\xff')).find("varint"), std::string::npos) << error_of(std::string(64, '\xff'));
}

TEST(OnnxImport, RefusesTruncatedFixtureAtEveryCut) {
  const std::string& bytes = fixture_bytes();
  ASSERT_GT(bytes.size(), 1000000u);
  const std::size_t n = bytes.size();
  for (std::size_t cut : {std::size_t{1}, std::size_t{2}, std::size_t{17}, std::size_t{100}, std::size_t{4000},
                          std::size_t{20000}, n / 7, n / 3, n / 2, n - 5000, n - 200, n - 20, n - 2, n - 1}) {
    const std::string e = error_of(bytes.substr(0, cut));
    EXPECT_NE(e, "") << "cut at " << cut << " of " << n << " imported";
    EXPECT_EQ(e.rfind("mem.onnx: ", 0), 0u) << e;
  }
  EXPECT_NE(error_of(bytes.substr(0, n / 2)).find("truncated"), std::string::npos) << error_of(bytes.substr(0, n / 2));
}

TEST(OnnxImport, CorruptBytesGiveAnErrorOrAValidGraphNeverACrash) {
  const std::string& original = fixture_bytes();
  // Flip bytes where the structure is: the nodes (before the first initializer) and the
  // graph inputs, outputs and opsets (after the last); the weights' bytes in between are data.
  std::size_t nodes_end = 0;
  {
    pb::Reader model(original);
    pb::Field f;
    while (model.next(&f) && f.number != 7) {
    }
    ASSERT_EQ(f.number, 7u);
    pb::Reader graph(f.bytes, f.offset);
    pb::Field g;
    while (graph.next(&g) && g.number == 1) nodes_end = g.offset + g.bytes.size();
  }
  const std::size_t tail = 600;
  ASSERT_GT(nodes_end, 1000u);
  std::mt19937 gen(7);
  std::uniform_int_distribution<std::size_t> where(0, nodes_end + tail - 1);
  std::uniform_int_distribution<int> value(0, 255);
  std::string bytes = original;
  int errors = 0, imported = 0;
  constexpr int kTrials = 60;
  for (int t = 0; t < kTrials; ++t) {
    std::vector<std::pair<std::size_t, char>> saved;
    for (int k = 0; k < 1 + t % 3; ++k) {
      std::size_t i = where(gen);
      if (i >= nodes_end) i = original.size() - tail + (i - nodes_end);
      saved.emplace_back(i, bytes[i]);
      bytes[i] = static_cast<char>(value(gen));
    }
    try {
      const FloatGraph g = import_onnx_bytes(bytes, "flipped.onnx");
      EXPECT_EQ(validate(g), "");
      ++imported;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("flipped.onnx: ", 0), 0u) << e.what();
      ++errors;
    }
    for (auto it = saved.rbegin(); it != saved.rend(); ++it) bytes[it->first] = it->second;
  }
  std::cout << "[ figures  ] " << kTrials << " corrupted copies: " << errors << " refused, " << imported
            << " imported (flips in names/values that stay consistent)\n";
  EXPECT_GT(errors, kTrials / 3);
  // A length prefix made huge is a clean error too.
  std::string huge = original;
  huge[1] = '\xff';
  EXPECT_NE(error_of(huge), "");
}

TEST(ProtobufWire, RejectsMalformedFields) {
  auto parse_all = [](const std::string& s) {
    pb::Reader r(s, 10);
    pb::Field f;
    while (r.next(&f)) {
    }
  };
  EXPECT_NO_THROW(parse_all(std::string("\x08\x96\x01", 3)));
  EXPECT_THROW(parse_all(std::string("\x08\x96", 2)), pb::ParseError);                // truncated varint
  EXPECT_THROW(parse_all(std::string("\x0b\x00", 2)), pb::ParseError);                // group wire type
  EXPECT_THROW(parse_all(std::string("\x12\x05\x01\x02", 4)), pb::ParseError);        // length past end
  EXPECT_THROW(parse_all(std::string("\x0d\x01\x02", 3)), pb::ParseError);            // truncated fixed32
  EXPECT_THROW(parse_all(std::string("\x08") + std::string(11, '\x80')), pb::ParseError);  // over-long varint
  EXPECT_THROW(parse_all(std::string("\x00\x01", 2)), pb::ParseError);                // field number 0
  try {
    parse_all(std::string("\x12\x05\x01\x02", 4));
  } catch (const pb::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("at byte 12"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rapl::graph
