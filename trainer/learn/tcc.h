#pragma once
/// @file
/// The TCC baseline (temporal cycle-consistency, Dwibedi et al. 2019, as used by the paper): a
/// linear head on the standardised frozen-backbone features, trained on unlabeled expert demos
/// only (no preferences, no rewards) so that every frame of one demo, mapped to its soft nearest
/// neighbour in another demo and back, lands near where it started (cycle-back regression with
/// the variance-aware loss of the TCC paper). The reward of a frame is the negative Euclidean
/// distance of its embedding to the goal embedding: the mean embedding of the demos' last frames
/// (`rapl eval` uses that in the 2D world and, as the paper, the OT reward over TCC embeddings
/// against the demos in the arm world).
#include <cstdint>
#include <vector>

#include "trainer/learn/features.h"

namespace rapl::learn {

struct TccModel {
  torch::Tensor mean, inv_std;  ///< F: standardisation (statistics of the demo frames)
  torch::Tensor weight, bias;   ///< dim x F, dim
  torch::Tensor goal;           ///< dim
  torch::Tensor embed(const torch::Tensor& features) const;
  /// Per-frame reward of T x F features -> T: -|| embed(x_t) - goal ||.
  torch::Tensor reward(const torch::Tensor& features) const;
};

struct TccTrainOptions {
  int embedding_dim = 32;
  double temperature = 1.0;      ///< of the soft nearest neighbour and cycle-back softmaxes
  double variance_weight = 1e-3; ///< lambda of the log-variance term
  int steps = 400;               ///< one step = one random ordered pair of demos
  double learning_rate = 1e-2;
  std::uint64_t seed = 0;
  bool progress = true;
};

/// Trains on every episode of `demos` (at least two). @throws std::runtime_error for fewer
/// than two demos or a non-finite loss (naming the step).
TccModel train_tcc(const DatasetFeatures& demos, const TccTrainOptions& options);

/// The cycle-back regression loss of one ordered pair of embedded sequences (U: n x d, V: m x d),
/// averaged over U's frames; frame indices are normalised to [0, 1]. Differentiable.
torch::Tensor tcc_cycle_loss(const torch::Tensor& u, const torch::Tensor& v, double temperature,
                             double variance_weight);

}  // namespace rapl::learn
