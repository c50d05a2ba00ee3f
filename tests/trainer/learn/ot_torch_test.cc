// The trainer's differentiable OT: agrees with the shared C++ Sinkhorn and with exact OT as
// eps -> 0, holds its marginals, pads correctly, its gradients match finite differences, and its
// scaling-domain and log-domain iterations agree.
#include "trainer/learn/ot_torch.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "shared/ot/exact_assignment.h"
#include "shared/ot/sinkhorn.h"

namespace rapl::learn {
namespace {

ot::Matrix<double> to_eigen(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat64).contiguous();
  ot::Matrix<double> m(c.size(0), c.size(1));
  for (long i = 0; i < c.size(0); ++i)
    for (long j = 0; j < c.size(1); ++j) m(i, j) = c[i][j].item<double>();
  return m;
}

torch::Tensor rand_seq(long n, long d, int seed) {
  torch::manual_seed(seed);
  return torch::randn({n, d}, torch::kFloat64);
}

TEST(TorchOt, AgreesWithTheSharedSinkhorn) {
  for (double eps : {0.05, 0.2, 1.0}) {
    const torch::Tensor x = rand_seq(7, 4, 1), y = rand_seq(9, 4, 2);
    TorchOtParams p;
    p.epsilon = eps;
    p.max_iterations = 2000;
    p.tolerance = 1e-12;
    const TorchOtResult r = entropic_ot(x.unsqueeze(0), y.unsqueeze(0), p);
    ot::SinkhornParams sp;
    sp.epsilon = eps;
    sp.tolerance = 1e-12;
    sp.max_iterations = 100000;
    const auto ref = ot::solve_entropic_ot<double>(to_eigen(x), to_eigen(y), sp);
    ASSERT_EQ(ref.status, ot::OtStatus::kOk);
    EXPECT_NEAR(r.total_cost.item<double>(), ref.total_cost, 1e-9) << "eps " << eps;
    const auto plan = to_eigen(r.plan[0]);
    EXPECT_LT((plan - ref.plan).cwiseAbs().maxCoeff(), 1e-9) << "eps " << eps;
    const torch::Tensor reward = ot_row_reward(r)[0];
    for (long t = 0; t < 7; ++t) EXPECT_NEAR(reward[t].item<double>(), ref.row_reward(t), 1e-8);
  }
}

TEST(TorchOt, MarginalsHold) {
  TorchOtParams p;
  p.epsilon = 0.1;
  p.max_iterations = 500;
  p.tolerance = 1e-10;
  const TorchOtResult r = entropic_ot(rand_seq(6, 3, 3).unsqueeze(0), rand_seq(8, 3, 4).unsqueeze(0), p);
  EXPECT_LT((r.plan[0].sum(1) - 1.0 / 6).abs().max().item<double>(), 1e-8);
  EXPECT_LT((r.plan[0].sum(0) - 1.0 / 8).abs().max().item<double>(), 1e-8);
}

TEST(TorchOt, ApproachesExactOtAsEpsilonShrinks) {
  const torch::Tensor x = rand_seq(5, 3, 5), y = rand_seq(5, 3, 6);
  double exact = 0;
  ASSERT_EQ(ot::exact_uniform_ot_cost(to_eigen(cosine_cost(x, y)), &exact), ot::OtStatus::kOk);
  double previous_gap = 1e9;
  for (double eps : {0.1, 0.03, 0.01, 0.003}) {
    TorchOtParams p;
    p.epsilon = eps;
    p.max_iterations = 20000;
    p.tolerance = 1e-10;
    const double cost = entropic_ot(x.unsqueeze(0), y.unsqueeze(0), p).total_cost.item<double>();
    const double gap = cost - exact;
    EXPECT_GE(gap, -1e-9) << "the entropic plan cannot beat the exact optimum";
    EXPECT_LE(gap, previous_gap + 1e-12);
    previous_gap = gap;
  }
  EXPECT_LT(previous_gap, 5e-3);
}

TEST(TorchOt, SmallEpsilonIsStable) {
  TorchOtParams p;
  p.epsilon = 1e-3;
  p.max_iterations = 200;
  torch::manual_seed(13);
  const torch::Tensor x = torch::randn({3, 20, 8}), y = torch::randn({3, 25, 8});
  const TorchOtResult r = entropic_ot(x, y, p);
  EXPECT_TRUE(torch::isfinite(r.plan).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(r.total_cost).all().item<bool>());
}

TEST(TorchOt, PaddingCarriesNoMass) {
  for (double eps : {0.1, 1.0}) {  // the log domain, the scaling domain
  SCOPED_TRACE("eps " + std::to_string(eps));
  const torch::Tensor x = rand_seq(5, 4, 7), y = rand_seq(6, 4, 8);
  TorchOtParams p;
  p.epsilon = eps;
  p.max_iterations = 1000;
  p.tolerance = 1e-12;
  const double plain = entropic_ot(x.unsqueeze(0), y.unsqueeze(0), p).total_cost.item<double>();
  torch::Tensor xp = torch::zeros({2, 9, 4}, torch::kFloat64), yp = torch::zeros({2, 8, 4}, torch::kFloat64);
  xp[1].narrow(0, 0, 5).copy_(x);
  yp[1].narrow(0, 0, 6).copy_(y);
  xp[0].narrow(0, 0, 9).copy_(rand_seq(9, 4, 9));
  yp[0].narrow(0, 0, 8).copy_(rand_seq(8, 4, 10));
  const torch::Tensor xl = torch::tensor({9L, 5L}), yl = torch::tensor({8L, 6L});
  const TorchOtResult r = entropic_ot(xp, yp, p, xl, yl);
  EXPECT_NEAR(r.total_cost[1].item<double>(), plain, 1e-9);
  EXPECT_LT(r.plan[1].narrow(0, 5, 4).abs().max().item<double>(), 1e-12);
  const torch::Tensor reward = ot_row_reward(r, xl);
  EXPECT_NEAR(-reward[1].narrow(0, 0, 5).sum().item<double>() / 5, plain, 1e-9);
  }
}

TEST(TorchOt, GradientsMatchFiniteDifferences) {
  for (double eps : {0.2, 1.0}) {  // the log domain, the scaling domain
  SCOPED_TRACE("eps " + std::to_string(eps));
  TorchOtParams p;
  p.epsilon = eps;
  p.max_iterations = 300;
  p.tolerance = 0;  // a fixed number of iterations: the function differentiated is fixed
  torch::Tensor x = rand_seq(4, 3, 11).unsqueeze(0).set_requires_grad(true);
  const torch::Tensor y = rand_seq(5, 3, 12).unsqueeze(0);
  const torch::Tensor cost = entropic_ot(x, y, p).total_cost.sum();
  const torch::Tensor grad = torch::autograd::grad({cost}, {x})[0];
  const double h = 1e-6;
  for (long i = 0; i < 4; ++i) {
    for (long k = 0; k < 3; ++k) {
      torch::NoGradGuard no_grad;
      torch::Tensor xp = x.detach().clone(), xm = x.detach().clone();
      xp[0][i][k] += h;
      xm[0][i][k] -= h;
      const double fd = (entropic_ot(xp, y, p).total_cost.item<double>() -
                         entropic_ot(xm, y, p).total_cost.item<double>()) / (2 * h);
      EXPECT_NEAR(grad[0][i][k].item<double>(), fd, 1e-6 * std::max(1.0, std::abs(fd)))
          << "x[" << i << "][" << k << "]";
    }
  }
  }
}

TEST(TorchOt, ScalingAndLogDomainsAgree) {
  // The same iterations in two parametrisations: plans, costs, iteration counts and gradients
  // agree to rounding, padding included.
  torch::Tensor x = torch::zeros({2, 9, 4}, torch::kFloat64), y = torch::zeros({2, 8, 4}, torch::kFloat64);
  x[0].copy_(rand_seq(9, 4, 21));
  y[0].copy_(rand_seq(8, 4, 22));
  x[1].narrow(0, 0, 6).copy_(rand_seq(6, 4, 23));
  y[1].narrow(0, 0, 5).copy_(rand_seq(5, 4, 24));
  const torch::Tensor xl = torch::tensor({9L, 6L}), yl = torch::tensor({8L, 5L});
  for (double eps : {0.25, 0.5, 1.0, 3.0}) {
    SCOPED_TRACE("eps " + std::to_string(eps));
    TorchOtParams p;
    p.epsilon = eps;
    p.max_iterations = 1000;
    p.tolerance = 1e-9;
    TorchOtParams log_p = p, scaling_p = p;
    log_p.scaling_min_epsilon = std::numeric_limits<double>::infinity();
    scaling_p.scaling_min_epsilon = 0.25;
    const torch::Tensor xg = x.clone().set_requires_grad(true), xs = x.clone().set_requires_grad(true);
    const TorchOtResult a = entropic_ot(xg, y, log_p, xl, yl), b = entropic_ot(xs, y, scaling_p, xl, yl);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_LT((a.plan - b.plan).abs().max().item<double>(), 1e-12);
    EXPECT_LT((a.total_cost - b.total_cost).abs().max().item<double>(), 1e-12);
    const torch::Tensor ga = torch::autograd::grad({a.total_cost.sum()}, {xg})[0];
    const torch::Tensor gb = torch::autograd::grad({b.total_cost.sum()}, {xs})[0];
    EXPECT_LT((ga - gb).abs().max().item<double>(), 1e-10);
    for (const auto* g : {&ga, &gb})
      EXPECT_TRUE(torch::equal((*g)[1].narrow(0, 6, 3), torch::zeros({3, 4}, torch::kFloat64)))
          << "padded frames get no gradient";
  }
  // Float32, as training runs, at the tuned eps: agreement to float rounding.
  TorchOtParams p;
  p.epsilon = 1.0;
  TorchOtParams log_p = p;
  log_p.scaling_min_epsilon = std::numeric_limits<double>::infinity();
  const torch::Tensor xf = x.to(torch::kFloat32), yf = y.to(torch::kFloat32);
  EXPECT_LT((entropic_ot(xf, yf, p, xl, yl).total_cost - entropic_ot(xf, yf, log_p, xl, yl).total_cost)
                .abs().max().item<double>(), 1e-6);
}

TEST(TorchOt, RejectsBadShapesAndParameters) {
  TorchOtParams p;
  EXPECT_THROW(entropic_ot(torch::zeros({2, 3}), torch::zeros({2, 3}), p), std::invalid_argument);
  EXPECT_THROW(entropic_ot(torch::zeros({1, 3, 2}), torch::zeros({1, 3, 4}), p), std::invalid_argument);
  p.epsilon = 0;
  EXPECT_THROW(entropic_ot(torch::ones({1, 3, 2}), torch::ones({1, 3, 2}), p), std::invalid_argument);
  p.epsilon = 1.0;
  const torch::Tensor l0 = torch::tensor({0L}), l3 = torch::tensor({3L});
  EXPECT_THROW(entropic_ot(torch::ones({1, 3, 2}), torch::ones({1, 3, 2}), p, l0, l3), std::invalid_argument);
  EXPECT_THROW(entropic_ot(torch::ones({1, 3, 2}), torch::ones({1, 3, 2}), p, l3, torch::tensor({4L})),
               std::invalid_argument);
  p.epsilon = 0.1;
  p.scaling_min_epsilon = 0.1;  // the scaling domain is not safe that low
  EXPECT_THROW(entropic_ot(torch::ones({1, 3, 2}), torch::ones({1, 3, 2}), p), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::learn
