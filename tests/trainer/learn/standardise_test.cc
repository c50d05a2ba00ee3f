// The standardisation and PCA start the learned heads share: hand-computed statistics, the
// constant-column guard, the floor for nearly dead columns, the principal axis of points on a line, and bad shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "trainer/learn/standardise.h"

namespace rapl::learn {
namespace {

TEST(Standardisation, HandComputedMeanAndSampleStd) {
  // Column 0: 1, 2, 3, 6 (mean 3, unbiased variance (4+1+0+9)/3 = 14/3); column 1 constant.
  const torch::Tensor x = torch::tensor({1.0, 5.0, 2.0, 5.0, 3.0, 5.0, 6.0, 5.0}, torch::kFloat64).view({4, 2});
  const Standardisation s = fit_standardisation(x);
  EXPECT_DOUBLE_EQ(s.mean[0].item<double>(), 3.0);
  EXPECT_DOUBLE_EQ(s.mean[1].item<double>(), 5.0);
  EXPECT_NEAR(s.inv_std[0].item<double>(), 1.0 / (std::sqrt(14.0 / 3.0) + 1e-6), 1e-12);
  EXPECT_DOUBLE_EQ(s.inv_std[1].item<double>(), 1e6);  // constant column: finite, not inf
  const torch::Tensor z = s.apply(x);
  EXPECT_NEAR(z.mean(0)[0].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(z.std(0)[0].item<double>(), 1.0, 1e-6);
  EXPECT_TRUE((z.select(1, 1) == 0).all().item<bool>());
  EXPECT_EQ(s.mean.scalar_type(), torch::kFloat64);  // keeps the rows' dtype
}

TEST(Standardisation, FloorsANearlyDeadColumnAtOnePercentOfTheMedianDeviation) {
  // Columns 0-2 live (deviations 1, 2, 3 times that of 0, 1, 2, 3, 4, 5), column 3 a ReLU channel
  // that fired once, faintly: its own deviation would scale it by ~1e5, the floor by 100 / median.
  torch::Tensor x = torch::zeros({6, 4}, torch::kFloat64);
  const torch::Tensor t = torch::arange(6, torch::kFloat64);
  x.select(1, 0).copy_(t);
  x.select(1, 1).copy_(2 * t);
  x.select(1, 2).copy_(3 * t);
  x[5][3] = 1e-5;
  const Standardisation s = fit_standardisation(x);
  const double sd = std::sqrt(17.5 / 5.0);  // of 0..5
  for (int c = 0; c < 3; ++c)  // live columns: exactly 1 / (std + 1e-6), as before the floor
    EXPECT_DOUBLE_EQ(s.inv_std[c].item<double>(), 1.0 / (x.select(1, c).std().item<double>() + 1e-6)) << c;
  // Median of (sd, 2 sd, 3 sd, ~4e-6) is torch's lower middle value, sd; the floor is 0.01 sd.
  EXPECT_NEAR(s.inv_std[3].item<double>(), 1.0 / (0.01 * sd + 1e-6), 1e-9);
  EXPECT_LT(s.apply(x).abs().max().item<double>(), 3.0);  // no column swamps the rest
}

TEST(Standardisation, AppliesToSequencesOfRows) {
  const torch::Tensor x = torch::arange(30, torch::kFloat32).view({10, 3}).pow(1.5);
  const Standardisation s = fit_standardisation(x);
  const torch::Tensor batch = x.view({2, 5, 3});  // B x T x F, as RAPL's padded batches
  EXPECT_TRUE(torch::allclose(s.apply(batch).view({10, 3}), s.apply(x)));
}

TEST(Standardisation, RejectsBadShapes) {
  EXPECT_THROW(fit_standardisation(torch::zeros({1, 4})), std::invalid_argument);  // one frame: no std
  EXPECT_THROW(fit_standardisation(torch::zeros({5})), std::invalid_argument);
  EXPECT_THROW(fit_standardisation(torch::zeros({5, 0})), std::invalid_argument);
}

TEST(PcaProjection, FindsTheLineAndCentresIt) {
  // Points along direction (3, 4, 0) / 5 through (1, 1, 1) plus a wobble of 1e-3 in z, which
  // tilts the axis by about 1e-5.
  const long n = 20;
  torch::Tensor z = torch::zeros({n, 3}, torch::kFloat64);
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) - 9.5, w = (i % 2 ? 1e-3 : -1e-3);
    z[i][0] = 1.0 + 0.6 * t;
    z[i][1] = 1.0 + 0.8 * t;
    z[i][2] = 1.0 + w;
  }
  const LinearMap p = pca_projection(z, 1);
  ASSERT_EQ(p.weight.sizes(), (std::vector<long>{1, 3}));
  EXPECT_NEAR(std::abs(p.weight[0][0].item<double>()), 0.6, 1e-4);
  EXPECT_NEAR(std::abs(p.weight[0][1].item<double>()), 0.8, 1e-4);
  EXPECT_NEAR(p.weight[0][2].item<double>(), 0.0, 1e-4);
  const torch::Tensor y = torch::nn::functional::linear(z, p.weight, p.bias);
  EXPECT_NEAR(y.mean().item<double>(), 0.0, 1e-12);  // the centre maps to 0
  EXPECT_NEAR(y.std().item<double>(), z.select(1, 0).std().item<double>() / 0.6, 1e-6);  // distances along the line kept
}

TEST(PcaProjection, RejectsBadDimensions) {
  const torch::Tensor z = torch::arange(12, torch::kFloat64).view({4, 3}).pow(2);
  EXPECT_THROW(pca_projection(z, 0), std::invalid_argument);
  EXPECT_THROW(pca_projection(z, 4), std::invalid_argument);
  EXPECT_THROW(pca_projection(torch::zeros({4}), 1), std::invalid_argument);
  EXPECT_EQ(pca_projection(z, 3).weight.sizes(), (std::vector<long>{3, 3}));
}

}  // namespace
}  // namespace rapl::learn
