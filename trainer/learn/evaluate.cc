#include "trainer/learn/evaluate.h"

#include <cmath>
#include <limits>

#include "shared/stats/rank_correlation.h"
#include "shared/stats/summary.h"
#include "trainer/learn/standardise.h"

namespace rapl::learn {

std::map<std::string, std::vector<double>> read_gt_rewards(const std::filesystem::path& dataset,
                                                           const data::Manifest& manifest,
                                                           const std::vector<std::string>& ids) {
  std::map<std::string, std::vector<double>> out;
  for (const auto& id : ids) {
    const data::EpisodeEntry* e = manifest.find(id);
    if (!e) throw std::runtime_error("episode '" + id + "' is not in " + dataset.string());
    if (e->states.empty()) throw std::runtime_error(dataset.string() + ": episode " + id + " has no GT rewards");
    std::vector<double> r;
    for (const auto& rec : data::read_states(dataset / e->states, manifest.state_names.size()))
      r.push_back(rec.reward);
    out[id] = std::move(r);
  }
  return out;
}

MethodScore score_method(const std::string& name, const RewardFn& reward, const DatasetFeatures& f,
                         const std::vector<std::string>& ids,
                         const std::map<std::string, std::vector<double>>& gt,
                         const std::vector<prefs::Triplet>& triplets) {
  MethodScore s;
  s.method = name;
  std::vector<double> rhos, returns, gt_returns;
  std::map<std::string, double> learned_return;
  for (const auto& id : ids) {
    const std::vector<double> r = reward(id, f.at(id).features);
    const std::vector<double>& g = gt.at(id);
    if (r.size() != g.size())
      throw std::runtime_error(name + ": reward of " + id + " has " + std::to_string(r.size()) +
                               " frames, GT has " + std::to_string(g.size()));
    const stats::Correlation c = stats::spearman_rho(r, g);
    if (c.status == stats::StatsStatus::kOk) {
      rhos.push_back(c.value);
      const data::EpisodeEntry* e = f.manifest.find(id);
      const std::string category = e ? e->category : "unknown";
      s.rho_by_category[category] += c.value;
      ++s.videos_by_category[category];
    } else {
      ++s.skipped;
    }
    double sum = 0, gsum = 0;
    for (std::size_t t = 0; t < r.size(); ++t) sum += r[t], gsum += g[t];
    returns.push_back(sum);
    gt_returns.push_back(gsum);
    learned_return[id] = sum;
  }
  for (auto& [category, sum] : s.rho_by_category) sum /= s.videos_by_category.at(category);
  s.videos = static_cast<int>(rhos.size());
  const auto ms = stats::mean_std(rhos);
  s.rho_mean = rhos.empty() ? std::nan("") : ms.mean;
  s.rho_std = rhos.size() < 2 ? 0.0 : ms.stddev;
  const stats::Correlation tau = stats::kendall_tau_b(returns, gt_returns);
  s.kendall_tau = tau.status == stats::StatsStatus::kOk ? tau.value : std::nan("");
  int correct = 0, total = 0;
  for (const auto& t : triplets) {
    const auto c = learned_return.find(t.closer), x = learned_return.find(t.farther);
    if (c == learned_return.end() || x == learned_return.end()) continue;
    ++total;
    correct += c->second > x->second;
  }
  s.triplet_accuracy = total ? static_cast<double>(correct) / total : std::nan("");
  return s;
}

torch::Tensor ot_reward_embedded(const torch::Tensor& video, const std::vector<torch::Tensor>& demos,
                                 const TorchOtParams& ot, int* demo_index, std::vector<double>* demo_costs) {
  if (demos.empty()) throw std::invalid_argument("ot_reward: no demonstrations");
  torch::NoGradGuard no_grad;
  double best = std::numeric_limits<double>::infinity();
  torch::Tensor reward;
  if (demo_costs) demo_costs->clear();
  for (std::size_t k = 0; k < demos.size(); ++k) {
    const TorchOtResult r = entropic_ot(video.unsqueeze(0), demos[k].unsqueeze(0), ot);
    const double c = r.total_cost.item<double>();
    if (demo_costs) demo_costs->push_back(c);
    if (c < best) {
      best = c;
      reward = ot_row_reward(r)[0];
      if (demo_index) *demo_index = static_cast<int>(k);
    }
  }
  return reward;
}

torch::Tensor oracle_embedding(const std::vector<double>& gt, double lo, double hi) {
  torch::Tensor e = torch::empty({static_cast<long>(gt.size()), 2});
  const double span = hi > lo ? hi - lo : 1.0;
  for (std::size_t t = 0; t < gt.size(); ++t) {
    const double u = std::clamp((gt[t] - lo) / span, 0.0, 1.0);
    e[static_cast<long>(t)][0] = std::cos(M_PI * u);
    e[static_cast<long>(t)][1] = std::sin(M_PI * u);
  }
  return e;
}

RewardFn fit_linear_probe(const DatasetFeatures& f, const std::vector<std::string>& train_ids,
                          const std::map<std::string, std::vector<double>>& gt, double ridge) {
  std::vector<torch::Tensor> xs;
  std::vector<double> ys;
  for (const auto& id : train_ids) {
    xs.push_back(f.at(id).features.to(torch::kFloat64));
    const auto& g = gt.at(id);
    ys.insert(ys.end(), g.begin(), g.end());
  }
  const torch::Tensor x = torch::cat(xs, 0);
  const Standardisation s = fit_standardisation(x);
  const torch::Tensor z = torch::cat({s.apply(x), torch::ones({x.size(0), 1}, torch::kFloat64)}, 1);
  const torch::Tensor y = torch::tensor(ys, torch::kFloat64).unsqueeze(1);
  const torch::Tensor a = z.t().matmul(z) + ridge * torch::eye(z.size(1), torch::kFloat64);
  const torch::Tensor w = torch::linalg::solve(a, z.t().matmul(y), true);
  return [s, w](const std::string&, const torch::Tensor& features) {
    const torch::Tensor fz = s.apply(features.to(torch::kFloat64));
    const torch::Tensor r = torch::cat({fz, torch::ones({fz.size(0), 1}, torch::kFloat64)}, 1).matmul(w).squeeze(1);
    return std::vector<double>(r.data_ptr<double>(), r.data_ptr<double>() + r.numel());
  };
}

}  // namespace rapl::learn
