#include "trainer/learn/rlhf.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "shared/random/rng.h"
#include "trainer/cli/progress.h"
#include "trainer/learn/rapl_model.h"
#include "trainer/learn/standardise.h"

namespace rapl::learn {
namespace {

// Loss of a batch: -log sigma(R_better - R_worse) over the three pairs of every triplet.
torch::Tensor pair_loss(const RlhfModel& m, const DatasetFeatures& f, const std::vector<prefs::Triplet>& ts,
                        torch::Tensor* correct = nullptr) {
  std::vector<torch::Tensor> diffs;
  for (const auto& t : ts) {
    const torch::Tensor ra = m.reward(f.at(t.anchor).features).sum();
    const torch::Tensor rc = m.reward(f.at(t.closer).features).sum();
    const torch::Tensor rf = m.reward(f.at(t.farther).features).sum();
    diffs.push_back(ra - rc);
    diffs.push_back(ra - rf);
    diffs.push_back(rc - rf);
  }
  const torch::Tensor d = torch::stack(diffs);
  if (correct) *correct = (d > 0).to(torch::kDouble).mean();
  return torch::nn::functional::softplus(-d).mean();
}

}  // namespace

torch::Tensor RlhfModel::reward(const torch::Tensor& features) const {
  return torch::sigmoid(((features - mean) * inv_std).matmul(weight) + bias);
}

RlhfModel train_rlhf(const DatasetFeatures& f, const std::vector<prefs::Triplet>& triplets,
                     const RlhfTrainOptions& o) {
  check_triplets(f, triplets);
  if (triplets.size() < 2) throw std::runtime_error("need at least 2 triplets to train");
  torch::manual_seed(static_cast<std::int64_t>(o.seed & 0x7FFFFFFFFFFFFFFFULL));
  Rng rng(o.seed);
  std::vector<prefs::Triplet> shuffled = triplets;
  for (std::size_t i = shuffled.size(); i > 1; --i) std::swap(shuffled[i - 1], shuffled[rng.below(i)]);
  ValidationSplit split = split_validation(shuffled, o.validation_fraction);
  const std::vector<prefs::Triplet> val = std::move(split.validation);
  std::vector<prefs::Triplet> train = std::move(split.train);

  RlhfModel m;
  std::set<std::string> seen;
  for (const auto& t : train) seen.insert({t.anchor, t.closer, t.farther});
  std::vector<torch::Tensor> rows;
  for (const auto& id : seen) rows.push_back(f.at(id).features);
  const Standardisation s = fit_standardisation(torch::cat(rows, 0));
  m.mean = s.mean;
  m.inv_std = s.inv_std;
  m.weight = (0.01 * torch::randn({f.dim})).set_requires_grad(true);
  m.bias = torch::zeros({}).set_requires_grad(true);
  torch::optim::Adam opt({m.weight, m.bias}, torch::optim::AdamOptions(o.learning_rate).weight_decay(o.weight_decay));

  double best = std::numeric_limits<double>::infinity();
  torch::Tensor best_w = m.weight.detach().clone(), best_b = m.bias.detach().clone();
  cli::Progress bar("train rlhf", static_cast<std::size_t>(o.epochs), "epochs");
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (std::size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng.below(i)]);
    for (std::size_t s = 0, step = 1; s < train.size(); s += static_cast<std::size_t>(o.batch), ++step) {
      const std::vector<prefs::Triplet> batch(train.begin() + static_cast<long>(s),
                                              train.begin() + static_cast<long>(std::min(train.size(), s + o.batch)));
      const torch::Tensor loss = pair_loss(m, f, batch);
      if (!std::isfinite(loss.item<double>()))
        throw std::runtime_error("RLHF training diverged: loss is " + std::to_string(loss.item<double>()) +
                                 " at epoch " + std::to_string(epoch + 1) + ", step " + std::to_string(step) +
                                 " (counted from 1)");
      opt.zero_grad();
      loss.backward();
      opt.step();
    }
    torch::NoGradGuard no_grad;
    const double v = pair_loss(m, f, val).item<double>();
    if (v < best) {
      best = v;
      best_w = m.weight.detach().clone();
      best_b = m.bias.detach().clone();
    }
    if (o.progress) bar.update(static_cast<std::size_t>(epoch + 1));
  }
  if (o.progress) bar.finish();
  m.weight = best_w;
  m.bias = best_b;
  return m;
}

}  // namespace rapl::learn
