// The TCC baseline: the cycle-back loss on hand-built sequences, and training on synthetic demos
// whose features carry task progress in one direction among strong distractors.
#include <gtest/gtest.h>

#include <cmath>

#include "shared/random/rng.h"
#include "shared/stats/rank_correlation.h"
#include "trainer/learn/tcc.h"

namespace rapl::learn {
namespace {

TEST(TccLoss, SmallForAlignedSequencesLargeForShuffled) {
  // Two demos moving along the same well-separated path: cycling back lands where it started.
  const long n = 10;
  torch::Tensor u = torch::zeros({n, 2}), v = torch::zeros({n, 2}), w = torch::zeros({n, 2});
  const long perm[n] = {7, 2, 9, 0, 5, 3, 8, 1, 6, 4};
  for (long t = 0; t < n; ++t) {
    u[t][0] = 3.0 * t;
    v[t][0] = 3.0 * t + 0.1;
    w[t][0] = 3.0 * perm[t];
  }
  const double aligned = tcc_cycle_loss(u, v, 1.0, 0.0).item<double>();
  // Against itself with its frames shuffled the cycle still returns (every frame has its twin),
  // but against a sequence that collapses to one point it cannot.
  const double collapsed = tcc_cycle_loss(u, torch::zeros({n, 2}), 1.0, 0.0).item<double>();
  EXPECT_LT(aligned, 0.05);
  EXPECT_GT(collapsed, 1.0);
  EXPECT_LT(tcc_cycle_loss(u, w, 1.0, 0.0).item<double>(), 0.05);
  // Differentiable.
  torch::Tensor x = v.clone().set_requires_grad(true);
  tcc_cycle_loss(u, x, 1.0, 1e-3).backward();
  EXPECT_TRUE(torch::isfinite(x.grad()).all().item<bool>());
}

DatasetFeatures demos(int count, std::uint64_t seed) {
  DatasetFeatures f;
  f.topology = "synthetic";
  f.dim = 12;
  Rng rng(seed);
  torch::manual_seed(static_cast<long>(seed));
  for (int e = 0; e < count; ++e) {
    const int len = 20 + static_cast<int>(rng.below(10));
    torch::Tensor x = 0.05 * torch::randn({len, 12});
    const double phase = rng.uniform(0, 6);
    for (int t = 0; t < len; ++t) {
      const double progress = static_cast<double>(t) / (len - 1);
      x[t][0] += 2.0 * progress;
      x[t][1] += 3.0 * std::sin(1.3 * t + phase);  // distractors unrelated to progress
      x[t][2] += 3.0 * rng.normal();
    }
    f.episodes.push_back({"demo-" + std::to_string(e), x});
  }
  return f;
}

TEST(TccTrain, RewardFollowsProgressOnNewDemos) {
  TccTrainOptions o;
  o.embedding_dim = 4;
  o.steps = 300;
  o.progress = false;
  o.seed = 3;
  const TccModel m = train_tcc(demos(8, 1), o);
  const DatasetFeatures test = demos(5, 99);
  double rho = 0;
  for (const auto& e : test.episodes) {
    const torch::Tensor r = m.reward(e.features).to(torch::kFloat64).contiguous();
    std::vector<double> reward(r.data_ptr<double>(), r.data_ptr<double>() + r.numel()), t(reward.size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i);
    rho += stats::spearman_rho(reward, t).value;
  }
  EXPECT_GT(rho / 5.0, 0.8);
  // Deterministic by seed.
  const TccModel again = train_tcc(demos(8, 1), o);
  EXPECT_TRUE(torch::equal(m.weight, again.weight));
}

TEST(TccTrain, NeedsTwoDemos) {
  TccTrainOptions o;
  o.progress = false;
  EXPECT_THROW(train_tcc(demos(1, 1), o), std::runtime_error);
  o.embedding_dim = 100;
  EXPECT_THROW(train_tcc(demos(3, 1), o), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::learn
