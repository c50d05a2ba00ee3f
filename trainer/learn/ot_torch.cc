#include "trainer/learn/ot_torch.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace rapl::learn {
namespace {

// Log marginals: log(1/len) on valid entries, a large negative number on padding (no mass, no
// NaN from -inf - -inf).
torch::Tensor log_marginal(const torch::Tensor& len, long size, long batch, torch::Dtype dtype) {
  constexpr double kNoMass = -1e4;
  if (!len.defined()) return torch::full({batch, size}, -std::log(static_cast<double>(size)), dtype);
  const torch::Tensor idx = torch::arange(size).unsqueeze(0).expand({batch, size});
  const torch::Tensor l = len.to(torch::kLong).unsqueeze(1);
  const torch::Tensor valid = idx < l;
  return torch::where(valid, -torch::log(l.to(dtype)).expand({batch, size}),
                      torch::full({batch, size}, kNoMass, dtype));
}

}  // namespace

torch::Tensor cosine_cost(const torch::Tensor& x, const torch::Tensor& y) {
  namespace F = torch::nn::functional;
  const auto xn = F::normalize(x, F::NormalizeFuncOptions().dim(-1).eps(1e-12));
  const auto yn = F::normalize(y, F::NormalizeFuncOptions().dim(-1).eps(1e-12));
  return 1.0 - xn.matmul(yn.transpose(-1, -2));
}

TorchOtResult entropic_ot(const torch::Tensor& x, const torch::Tensor& y, const TorchOtParams& p,
                          const torch::Tensor& x_len, const torch::Tensor& y_len) {
  if (x.dim() != 3 || y.dim() != 3 || x.size(0) != y.size(0) || x.size(2) != y.size(2))
    throw std::invalid_argument("entropic_ot: need x (B x n x d) and y (B x m x d)");
  if (!(p.epsilon > 0) || p.max_iterations < 1)
    throw std::invalid_argument("entropic_ot: epsilon must be > 0 and max_iterations >= 1");
  if (!(p.scaling_min_epsilon >= 0.25))
    throw std::invalid_argument("entropic_ot: the scaling domain is safe for epsilon >= 0.25 only (scaling_min_epsilon)");
  const long batch = x.size(0), n = x.size(1), m = y.size(1);
  for (const auto& [len, size] : {std::pair{&x_len, n}, std::pair{&y_len, m}})
    if (len->defined() && (len->numel() != batch || (*len < 1).any().item<bool>() || (*len > size).any().item<bool>()))
      throw std::invalid_argument("entropic_ot: every length must be in [1, " + std::to_string(size) + "], one per pair");
  const auto dtype = x.scalar_type();
  TorchOtResult r;
  r.cost = cosine_cost(x, y);
  const torch::Tensor log_a = log_marginal(x_len, n, batch, dtype);
  const torch::Tensor log_b = log_marginal(y_len, m, batch, dtype);
  const double eps = p.epsilon;
  // Padded entries get zero cost so they cannot dominate a logsumexp.
  torch::Tensor cost = r.cost;
  if (x_len.defined() || y_len.defined()) {
    const torch::Tensor valid = (log_a.unsqueeze(2) > -1e3) & (log_b.unsqueeze(1) > -1e3);
    cost = torch::where(valid, cost, torch::zeros_like(cost));
    r.cost = cost;
  }
  const torch::Tensor neg_c = -cost / eps;
  if (eps >= p.scaling_min_epsilon) {
    // Scaling domain: the same iterations as below with u = e^{f/eps}, v = e^{g/eps} and the
    // kernel K = e^{-C/eps} formed once, so an iteration is two batched mat-vecs instead of two
    // logsumexps. The cosine cost lies in [0, 2], so K >= e^{-2/eps} (>= e^{-4} at the default
    // threshold 0.5, >= e^{-8} at the lowest allowed, 0.25) and nothing under- or overflows.
    const torch::Tensor k = neg_c.exp();
    const torch::Tensor a = log_a.exp().unsqueeze(2), b = log_b.exp().unsqueeze(2);  // padding: 0
    torch::Tensor u, v = torch::ones({batch, m, 1}, x.options());  // g = 0, as below
    for (r.iterations = 1; r.iterations <= p.max_iterations; ++r.iterations) {
      u = a / k.bmm(v);
      v = b / k.transpose(1, 2).bmm(u);
      if (r.iterations % 10 == 0 || r.iterations == p.max_iterations) {
        torch::NoGradGuard no_grad;
        const double err = (u * k.bmm(v) - a).abs().sum({1, 2}).max().item<double>();
        if (err < p.tolerance) break;
      }
    }
    r.iterations = std::min(r.iterations, p.max_iterations);
    r.plan = u * k * v.transpose(1, 2);
    r.total_cost = (cost * r.plan).sum({1, 2});
    return r;
  }
  torch::Tensor f = torch::zeros({batch, n}, x.options());
  torch::Tensor g = torch::zeros({batch, m}, x.options());
  for (r.iterations = 1; r.iterations <= p.max_iterations; ++r.iterations) {
    f = eps * (log_a - torch::logsumexp(neg_c + g.unsqueeze(1) / eps, 2));
    g = eps * (log_b - torch::logsumexp(neg_c + f.unsqueeze(2) / eps, 1));
    if (r.iterations % 10 == 0 || r.iterations == p.max_iterations) {
      torch::NoGradGuard no_grad;
      const torch::Tensor log_plan = neg_c + (f.unsqueeze(2) + g.unsqueeze(1)) / eps;
      // After the g update columns are exact; the row error measures convergence.
      const double err = (torch::logsumexp(log_plan, 2).exp() - log_a.exp()).abs().sum(1).max().item<double>();
      if (err < p.tolerance) break;
    }
  }
  r.iterations = std::min(r.iterations, p.max_iterations);
  r.plan = torch::exp(neg_c + (f.unsqueeze(2) + g.unsqueeze(1)) / eps);
  r.total_cost = (cost * r.plan).sum({1, 2});
  return r;
}

torch::Tensor ot_row_reward(const TorchOtResult& r, const torch::Tensor& x_len) {
  const long batch = r.plan.size(0), n = r.plan.size(1);
  torch::Tensor scale = x_len.defined() ? x_len.to(r.plan.scalar_type()).unsqueeze(1)
                                        : torch::full({batch, 1}, static_cast<double>(n), r.plan.options());
  return -scale * (r.cost * r.plan).sum(2);
}

}  // namespace rapl::learn
