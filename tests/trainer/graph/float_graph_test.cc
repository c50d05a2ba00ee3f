// FloatGraph validation and the float executor against naive loops on random shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "trainer/graph/float_executor.h"
#include "trainer/graph/float_graph.h"

namespace rapl::graph {
namespace {

std::vector<float> random_vector(std::size_t n, std::mt19937& gen) {
  std::uniform_real_distribution<float> d(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = d(gen);
  return v;
}

// Naive NHWC convolution / max-pool, the obvious loops.
std::vector<float> naive_conv(const std::vector<float>& in, const Tensor& ti, const Op& op, const Tensor& to) {
  const Window& w = op.window;
  std::vector<float> out(to.elements());
  for (std::uint32_t oy = 0; oy < to.h; ++oy)
    for (std::uint32_t ox = 0; ox < to.w; ++ox)
      for (std::uint32_t co = 0; co < to.c; ++co) {
        double acc = op.bias[co];
        for (std::uint32_t ky = 0; ky < w.kernel_h; ++ky)
          for (std::uint32_t kx = 0; kx < w.kernel_w; ++kx) {
            const long iy = long(oy) * w.stride_h - w.pad_top + ky, ix = long(ox) * w.stride_w - w.pad_left + kx;
            if (iy < 0 || ix < 0 || iy >= long(ti.h) || ix >= long(ti.w)) continue;
            for (std::uint32_t ci = 0; ci < ti.c; ++ci)
              acc += double(op.weights[((co * w.kernel_h + ky) * w.kernel_w + kx) * ti.c + ci]) *
                     in[(iy * ti.w + ix) * ti.c + ci];
          }
        out[(oy * to.w + ox) * to.c + co] = op.relu ? std::max(float(acc), 0.0f) : float(acc);
      }
  return out;
}

std::vector<float> naive_max_pool(const std::vector<float>& in, const Tensor& ti, const Window& w, const Tensor& to) {
  std::vector<float> out(to.elements(), -std::numeric_limits<float>::infinity());
  for (std::uint32_t oy = 0; oy < to.h; ++oy)
    for (std::uint32_t ox = 0; ox < to.w; ++ox)
      for (std::uint32_t ky = 0; ky < w.kernel_h; ++ky)
        for (std::uint32_t kx = 0; kx < w.kernel_w; ++kx) {
          const long iy = long(oy) * w.stride_h - w.pad_top + ky, ix = long(ox) * w.stride_w - w.pad_left + kx;
          if (iy < 0 || ix < 0 || iy >= long(ti.h) || ix >= long(ti.w)) continue;
          for (std::uint32_t c = 0; c < ti.c; ++c) {
            float& o = out[(oy * to.w + ox) * to.c + c];
            o = std::max(o, in[(iy * ti.w + ix) * ti.c + c]);
          }
        }
  return out;
}

// input -> conv -> maxpool -> conv(1x1) ; add(conv1x1, pool) + relu -> gap -> fc
FloatGraph random_graph(std::mt19937& gen, Window cw, Window pw, std::uint32_t h, std::uint32_t w, std::uint32_t c1) {
  FloatGraph g;
  g.input = g.add_tensor("in", h, w, 3);
  Op conv;
  conv.name = "conv";
  conv.window = cw;
  conv.relu = true;
  conv.input0 = g.input;
  conv.output = g.add_tensor("c", artifact::window_output_size(h, cw.pad_top, cw.pad_bottom, cw.kernel_h, cw.stride_h),
                             artifact::window_output_size(w, cw.pad_left, cw.pad_right, cw.kernel_w, cw.stride_w), c1);
  conv.weights = random_vector(std::size_t{c1} * cw.kernel_h * cw.kernel_w * 3, gen);
  conv.bias = random_vector(c1, gen);
  g.ops.push_back(conv);
  const Tensor tc = g.tensors[conv.output];
  Op pool;
  pool.kind = OpKind::kMaxPool2D;
  pool.name = "pool";
  pool.window = pw;
  pool.input0 = conv.output;
  pool.output = g.add_tensor("p", artifact::window_output_size(tc.h, pw.pad_top, pw.pad_bottom, pw.kernel_h, pw.stride_h),
                             artifact::window_output_size(tc.w, pw.pad_left, pw.pad_right, pw.kernel_w, pw.stride_w), c1);
  g.ops.push_back(pool);
  const Tensor tp = g.tensors[pool.output];
  Op pw1;
  pw1.name = "pointwise";
  pw1.input0 = pool.output;
  pw1.output = g.add_tensor("q", tp.h, tp.w, c1);
  pw1.weights = random_vector(std::size_t{c1} * c1, gen);
  pw1.bias = random_vector(c1, gen);
  g.ops.push_back(pw1);
  Op add;
  add.kind = OpKind::kAdd;
  add.name = "add";
  add.input0 = pw1.output;
  add.input1 = pool.output;
  add.relu = true;
  add.output = g.add_tensor("s", tp.h, tp.w, c1);
  g.ops.push_back(add);
  Op gap;
  gap.kind = OpKind::kGlobalAvgPool;
  gap.name = "gap";
  gap.input0 = add.output;
  gap.output = g.add_tensor("g", 1, 1, c1);
  g.ops.push_back(gap);
  g.output = gap.output;
  append_fully_connected(&g, "fc", 5, random_vector(5 * c1, gen), random_vector(5, gen));
  return g;
}

TEST(FloatExecutor, MatchesNaiveLoopsOnRandomShapes) {
  std::mt19937 gen(42);
  std::uniform_int_distribution<std::uint32_t> u(0, 1000);
  for (int trial = 0; trial < 30; ++trial) {
    Window cw;
    cw.kernel_h = 1 + u(gen) % 5;
    cw.kernel_w = 1 + u(gen) % 5;
    cw.stride_h = 1 + u(gen) % 3;
    cw.stride_w = 1 + u(gen) % 3;
    cw.pad_top = u(gen) % cw.kernel_h;
    cw.pad_bottom = u(gen) % cw.kernel_h;
    cw.pad_left = u(gen) % cw.kernel_w;
    cw.pad_right = u(gen) % cw.kernel_w;
    Window pw;
    pw.kernel_h = pw.kernel_w = 1 + u(gen) % 3;
    pw.stride_h = pw.stride_w = 1 + u(gen) % 2;
    pw.pad_top = pw.pad_left = u(gen) % pw.kernel_h;
    pw.pad_bottom = pw.pad_right = u(gen) % pw.kernel_h;
    const std::uint32_t h = 6 + u(gen) % 14, w = 6 + u(gen) % 14, c1 = 1 + u(gen) % 9;
    const FloatGraph g = random_graph(gen, cw, pw, h, w, c1);
    ASSERT_EQ(validate(g), "") << to_string(g);
    FloatExecutor ex(g);
    const std::vector<float> x = random_vector(g.tensors[g.input].elements(), gen);
    ex.run(x);
    // Reference, op by op, on the executor's own inputs of each op.
    const std::vector<float> c = naive_conv(x, g.tensors[0], g.ops[0], g.tensors[1]);
    const auto got_c = ex.tensor(1);
    for (std::size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(got_c[i], c[i], 1e-5) << "trial " << trial << " conv " << i;
    const std::vector<float> p = naive_max_pool(c, g.tensors[1], pw, g.tensors[2]);
    const auto got_p = ex.tensor(2);
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_NEAR(got_p[i], p[i], 1e-5) << "trial " << trial << " pool " << i;
    std::vector<float> q = naive_conv(p, g.tensors[2], g.ops[2], g.tensors[3]);
    std::vector<double> mean(c1, 0.0);
    for (std::size_t i = 0; i < q.size(); ++i) mean[i % c1] += std::max(q[i] + p[i], 0.0f);
    for (double& m : mean) m /= static_cast<double>(q.size() / c1);
    const Op& fc = g.ops.back();
    for (std::uint32_t o = 0; o < 5; ++o) {
      double y = fc.bias[o];
      for (std::uint32_t i = 0; i < c1; ++i) y += fc.weights[o * c1 + i] * mean[i];
      ASSERT_NEAR(ex.output()[o], y, 1e-4) << "trial " << trial << " fc " << o;
    }
  }
}

TEST(FloatExecutor, RejectsInvalidGraphsAndInputs) {
  std::mt19937 gen(1);
  Window cw{3, 3, 1, 1, 1, 1, 1, 1}, pw{2, 2, 2, 2, 0, 0, 0, 0};
  FloatGraph good = random_graph(gen, cw, pw, 8, 8, 4);
  ASSERT_EQ(validate(good), "");
  FloatExecutor ex(good);
  EXPECT_THROW(ex.run(std::vector<float>(5)), std::invalid_argument);
  EXPECT_THROW(ex.tensor(999), std::out_of_range);

  auto broken = [&](auto edit) {
    FloatGraph g = good;
    edit(g);
    return validate(g);
  };
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[0].weights.pop_back(); }).find("'conv'"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[0].bias[1] = NAN; }).find("non-finite"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[0].window.pad_top = 3; }).find("padding"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[1].window.stride_h = 1; }).find("does not match"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[2].output = g.ops[1].output; }).find("second time"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { std::swap(g.ops[0], g.ops[1]); }).find("before it is written"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[3].input1 = 77; }).find("out of range"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.tensors[g.ops[3].output].c = 2; }).find("differ"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.ops[1].relu = true; }).find("fused ReLU"), std::string::npos);
  EXPECT_NE(broken([](FloatGraph& g) { g.preprocess.stddev[1] = 0; }).find("stddev"), std::string::npos);
  FloatGraph bad = good;
  bad.ops[0].weights.pop_back();
  EXPECT_THROW(FloatExecutor{bad}, std::invalid_argument);

  FloatGraph g = good;
  EXPECT_THROW(append_fully_connected(&g, "x", 3, std::vector<float>(4), std::vector<float>(3)), std::invalid_argument);
  EXPECT_THROW(append_fully_connected(&g, "x", 3, std::vector<float>(15), std::vector<float>(2)), std::invalid_argument);
  const std::uint32_t before = g.output;
  append_fully_connected(&g, "head", 3, std::vector<float>(15, 0.5f), {1, 2, 3});
  EXPECT_EQ(validate(g), "");
  EXPECT_EQ(g.ops.back().input0, before);
  EXPECT_EQ(g.tensors[g.output].c, 3u);
}

TEST(PreprocessFrame, ChannelOrderScaleMeanStddevAndResize) {
  FloatGraph g;
  g.input = g.add_tensor("in", 1, 2, 3);
  g.output = g.input;
  cv::Mat f(1, 2, CV_8UC3);
  f.at<cv::Vec3b>(0, 0) = {10, 20, 30};  // B, G, R
  f.at<cv::Vec3b>(0, 1) = {255, 0, 128};
  g.preprocess = Preprocess{};
  std::vector<float> x = preprocess_frame(g, f);
  ASSERT_EQ(x.size(), 6u);
  EXPECT_FLOAT_EQ(x[0], 30 / 255.0f);  // RGB
  EXPECT_FLOAT_EQ(x[2], 10 / 255.0f);
  EXPECT_FLOAT_EQ(x[3], 128 / 255.0f);
  g.preprocess.rgb = false;
  g.preprocess.pixel_scale = 1.0f;
  g.preprocess.mean[0] = 5;
  g.preprocess.stddev[0] = 2;
  x = preprocess_frame(g, f);
  EXPECT_FLOAT_EQ(x[0], (10 - 5) / 2.0f);  // BGR, (pixel - mean) / stddev
  EXPECT_FLOAT_EQ(x[1], 20.0f);
  EXPECT_FLOAT_EQ(x[3], (255 - 5) / 2.0f);
  // Another size is resized (INTER_AREA) to the input's.
  g.tensors[g.input] = {"in", 4, 6, 3};
  EXPECT_EQ(preprocess_frame(g, cv::Mat(8, 12, CV_8UC3, cv::Scalar(1, 2, 3))).size(), 72u);
  EXPECT_FLOAT_EQ(preprocess_frame(g, cv::Mat(8, 12, CV_8UC3, cv::Scalar(1, 2, 3)))[5], 3.0f);
  EXPECT_THROW(preprocess_frame(g, cv::Mat(8, 12, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW(preprocess_frame(g, cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::graph
