#pragma once
/// @file
/// Differentiable entropic optimal transport in libtorch, batched, for training. The same
/// problem as shared/ot/sinkhorn.h (cosine cost C = 1 - cos, uniform marginals, plan
/// P_ij = exp((f_i + g_j - C_ij) / eps)), with gradients by automatic differentiation through the
/// iterations. Below `scaling_min_epsilon` it iterates in the log domain, so small eps is stable;
/// at and above it (so at eps = 1, RaplTrainOptions' tuned default) the same iterations run on the scaling vectors
/// u = e^{f/eps}, v = e^{g/eps}, with no exponential per iteration. Both agree with each other and
/// with the shared C++ solver (tests/trainer/learn/ot_torch_test.cc).
///
/// Sequences of different lengths are padded: `x_len[b]` / `y_len[b]` give the valid frames of
/// pair b; padded frames carry no mass.
#include <torch/torch.h>

namespace rapl::learn {

struct TorchOtParams {
  double epsilon = 0.1;
  int max_iterations = 100;
  double tolerance = 1e-6;  ///< stop early when the L1 row-marginal error is below this
  /// Iterate in the scaling domain for epsilon >= this (the kernel e^{-C/eps} >= e^{-2/eps} is
  /// then well inside float32); infinity always uses the log domain. Must be >= 0.25.
  double scaling_min_epsilon = 0.5;
};

struct TorchOtResult {
  torch::Tensor plan;        ///< B x n x m
  torch::Tensor cost;        ///< B x n x m cost matrix
  torch::Tensor total_cost;  ///< B: <C, P>, the distance of the paper's likelihood
  int iterations = 0;
};

/// Cosine cost matrices: 1 - cos(x_i, y_j), B x n x m.
torch::Tensor cosine_cost(const torch::Tensor& x, const torch::Tensor& y);

/// Batched OT between x (B x n x d) and y (B x m x d). Lengths are optional (all frames valid
/// when undefined tensors are passed); given, each is B values in [1, n] (resp. [1, m]).
/// @throws std::invalid_argument for bad shapes, lengths or parameters.
TorchOtResult entropic_ot(const torch::Tensor& x, const torch::Tensor& y, const TorchOtParams& p,
                          const torch::Tensor& x_len = {}, const torch::Tensor& y_len = {});

/// Per-frame OT reward of x's frames against y: r_t = -n * sum_t' C_tt' P_tt' (the shared
/// solver's convention: minus the plan-weighted mean cost, in [-2, 0]). B x n.
torch::Tensor ot_row_reward(const TorchOtResult& r, const torch::Tensor& x_len = {});

}  // namespace rapl::learn
