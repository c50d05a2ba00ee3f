#include "trainer/learn/tcc.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "shared/random/rng.h"
#include "trainer/cli/progress.h"
#include "trainer/learn/standardise.h"

namespace rapl::learn {

torch::Tensor TccModel::embed(const torch::Tensor& features) const {
  return torch::nn::functional::linear((features - mean) * inv_std, weight, bias);
}

torch::Tensor TccModel::reward(const torch::Tensor& features) const {
  torch::NoGradGuard no_grad;
  return -(embed(features) - goal.unsqueeze(0)).norm(2, 1);
}

torch::Tensor tcc_cycle_loss(const torch::Tensor& u, const torch::Tensor& v, double temperature,
                             double variance_weight) {
  const long n = u.size(0);
  // Soft nearest neighbour of each u_i in V, then soft assignment of it back over U.
  const torch::Tensor alpha = torch::softmax(-torch::cdist(u, v).pow(2) / temperature, 1);  // n x m
  const torch::Tensor snn = alpha.matmul(v);                                                // n x d
  const torch::Tensor beta = torch::softmax(-torch::cdist(snn, u).pow(2) / temperature, 1); // n x n
  const torch::Tensor idx = torch::arange(n, u.options()) / static_cast<double>(std::max<long>(1, n - 1));
  const torch::Tensor mu = beta.matmul(idx);                                                 // n
  const torch::Tensor var = (beta * (idx.unsqueeze(0) - mu.unsqueeze(1)).pow(2)).sum(1) + 1e-6;
  return ((idx - mu).pow(2) / var + variance_weight * var.log()).mean();
}

TccModel train_tcc(const DatasetFeatures& demos, const TccTrainOptions& o) {
  if (demos.episodes.size() < 2) throw std::runtime_error("TCC needs at least two demonstrations");
  if (o.embedding_dim < 1 || o.embedding_dim > demos.dim)
    throw std::invalid_argument("TCC embedding dim must be in [1, feature dim " + std::to_string(demos.dim) + "]");
  for (const auto& e : demos.episodes)
    if (e.features.size(0) < 2) throw std::runtime_error("TCC: demo " + e.id + " has fewer than two frames");
  Rng rng(o.seed);
  TccModel m;
  const torch::Tensor all = torch::cat(demos.tensors(), 0);
  const Standardisation s = fit_standardisation(all);
  m.mean = s.mean;
  m.inv_std = s.inv_std;
  // Start from the PCA projection of the standardised demo frames, as RAPL does.
  const LinearMap pca = pca_projection(s.apply(all), o.embedding_dim);
  m.weight = pca.weight;
  m.bias = pca.bias;
  m.weight.set_requires_grad(true);
  m.bias.set_requires_grad(true);
  torch::optim::Adam opt({m.weight, m.bias}, torch::optim::AdamOptions(o.learning_rate));
  cli::Progress bar("train tcc", static_cast<std::size_t>(o.steps), "steps");
  const std::uint64_t k = demos.episodes.size();
  for (int step = 0; step < o.steps; ++step) {
    const std::uint64_t a = rng.below(k);
    std::uint64_t b = rng.below(k - 1);
    if (b >= a) ++b;
    const torch::Tensor u = m.embed(demos.episodes[a].features), v = m.embed(demos.episodes[b].features);
    torch::Tensor loss = tcc_cycle_loss(u, v, o.temperature, o.variance_weight) +
                         tcc_cycle_loss(v, u, o.temperature, o.variance_weight);
    const double value = loss.item<double>();
    if (!std::isfinite(value))
      throw std::runtime_error("TCC training diverged: loss is " + std::to_string(value) + " at step " + std::to_string(step));
    opt.zero_grad();
    loss.backward();
    opt.step();
    if (o.progress) bar.update(static_cast<std::size_t>(step + 1));
  }
  if (o.progress) bar.finish();
  m.weight = m.weight.detach();
  m.bias = m.bias.detach();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> last;
  for (const auto& e : demos.episodes) last.push_back(m.embed(e.features[e.features.size(0) - 1]));
  m.goal = torch::stack(last, 0).mean(0);
  return m;
}

}  // namespace rapl::learn
