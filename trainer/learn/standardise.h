#pragma once
/// @file
/// Feature standardisation and the PCA start every learned head shares. RAPL, RLHF, TCC and the
/// labelled linear probe standardise backbone features with statistics of their own training
/// frames (the backbone's pooled ReLU features are nearly parallel, mean pairwise cosine ~0.9997,
/// so cosine costs on them carry almost no signal); RAPL and TCC start their heads at the PCA
/// projection of the standardised frames.
#include <torch/torch.h>

namespace rapl::learn {

/// Per-column statistics of N x F rows: `mean` and `inv_std` = 1 / (max(std, floor) + 1e-6), both
/// F, in the rows' dtype. std is the unbiased sample deviation; floor is 1 % of the median column's
/// std, so a (nearly) constant column among live ones is scaled by at most about 100 / median std
/// instead of up to 1e6 (if most columns are constant the floor is 0 and a constant column gets
/// 1e6, finite, not inf).
struct Standardisation {
  torch::Tensor mean, inv_std;
  /// (x - mean) * inv_std, for any ... x F tensor.
  torch::Tensor apply(const torch::Tensor& x) const { return (x - mean) * inv_std; }
};

/// @throws std::invalid_argument unless `rows` is N x F with N >= 2 and F >= 1.
Standardisation fit_standardisation(const torch::Tensor& rows);

/// A linear map onto the first `dim` principal axes of N x F rows z: `weight` (dim x F, the top
/// right-singular vectors of the centred rows) and `bias` = -weight z̄, so z̄ maps to 0.
struct LinearMap {
  torch::Tensor weight, bias;
};
/// @throws std::invalid_argument unless z is N x F and 1 <= dim <= min(N, F).
LinearMap pca_projection(const torch::Tensor& z, long dim);

}  // namespace rapl::learn
