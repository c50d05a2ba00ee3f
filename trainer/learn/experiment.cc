#include "trainer/learn/experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>

#include "shared/random/rng.h"
#include "shared/stats/summary.h"
#include "trainer/cli/progress.h"
#include "trainer/data/dataset.h"
#include "trainer/io/atomic_file.h"
#include "trainer/learn/report_figures.h"
#include "trainer/report/plot.h"

namespace rapl::learn {
namespace fs = std::filesystem;

namespace {

std::vector<double> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat64).contiguous();
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

// `row` with the mean over seeds of each training's kept-epoch validation loss, accuracy and
// return accuracy (the last when the training had demos).
ExperimentRow with_validation(ExperimentRow row, const std::vector<RaplTrainHistory>& histories) {
  std::vector<double> loss, accuracy, return_accuracy;
  for (const auto& h : histories) {
    if (h.best_epoch < 0) continue;
    const auto best = static_cast<std::size_t>(h.best_epoch);
    loss.push_back(h.val_loss.at(best));
    accuracy.push_back(h.val_accuracy.at(best));
    if (best < h.val_return_accuracy.size()) return_accuracy.push_back(h.val_return_accuracy[best]);
  }
  if (!loss.empty()) {
    row.validation_loss = stats::mean(loss);
    row.validation_accuracy = stats::mean(accuracy);
  }
  if (!return_accuracy.empty() && return_accuracy.size() == loss.size())
    row.validation_return_accuracy = stats::mean(return_accuracy);
  return row;
}

ExperimentRow summarise(std::string method, int triplets, std::vector<MethodScore> scores) {
  ExperimentRow row;
  row.method = std::move(method);
  row.triplets = triplets;
  row.per_seed = std::move(scores);
  std::vector<double> rho, tau, acc;
  for (const auto& s : row.per_seed) {
    rho.push_back(s.rho_mean);
    tau.push_back(s.kendall_tau);
    acc.push_back(s.triplet_accuracy);
  }
  row.rho_mean = stats::mean(rho);
  row.rho_std = rho.size() > 1 ? stats::mean_std(rho).stddev : 0.0;
  row.tau_mean = stats::mean(tau);
  row.accuracy_mean = stats::mean(acc);
  if (!row.per_seed.empty())
    for (const auto& [category, unused] : row.per_seed.front().rho_by_category) {
      std::vector<double> by_seed;
      for (const auto& s : row.per_seed) {
        const auto it = s.rho_by_category.find(category);
        if (it != s.rho_by_category.end()) by_seed.push_back(it->second);
      }
      if (by_seed.size() == row.per_seed.size()) row.rho_by_category[category] = stats::mean(by_seed);
    }
  return row;
}

std::vector<std::vector<double>> to_matrix(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat64).contiguous();
  std::vector<std::vector<double>> out(static_cast<std::size_t>(c.size(0)));
  for (long i = 0; i < c.size(0); ++i) {
    const double* row = c.data_ptr<double>() + i * c.size(1);
    out[static_cast<std::size_t>(i)].assign(row, row + c.size(1));
  }
  return out;
}

// Adds to every report video its plan against the demo closest to the preferred video (the
// first one) under one representation. `embed` maps a report video to its embedding.
void add_couplings(std::vector<ReportVideo>& videos, const std::string& representation, int triplets,
                   const std::function<torch::Tensor(const ReportVideo&)>& embed,
                   const std::vector<torch::Tensor>& demos, const std::vector<std::string>& demo_ids,
                   const TorchOtParams& ot) {
  if (videos.empty()) return;
  torch::NoGradGuard no_grad;
  int k = 0;
  ot_reward_embedded(embed(videos.front()), demos, ot, &k);
  for (auto& v : videos) {
    const TorchOtResult r = entropic_ot(embed(v).unsqueeze(0), demos[static_cast<std::size_t>(k)].unsqueeze(0), ot);
    v.plans.push_back({representation, triplets, demo_ids[static_cast<std::size_t>(k)], r.total_cost.item<double>(),
                       to_matrix(r.plan[0])});
  }
}

// Min-max normalisation to [0, 1] with a method's range over all figure videos (constant:
// 0.5), so curves of different units share an axis and a video's level stays comparable.
std::vector<double> normalised(const std::vector<double>& r, double lo, double hi) {
  std::vector<double> out(r.size(), 0.5);
  if (hi - lo > 1e-12)
    for (std::size_t t = 0; t < r.size(); ++t) out[t] = (r[t] - lo) / (hi - lo);
  return out;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

std::vector<ReportVideo> pick_report_videos(const data::Manifest& manifest, const std::vector<std::string>& heldout,
                                            const std::map<std::string, std::vector<double>>& gt) {
  if (heldout.empty()) throw std::invalid_argument("pick_report_videos: no held-out video");
  std::vector<ReportVideo> out;
  for (const char* role : {"preferred", "disliked"}) {
    const bool high = std::string(role) == "preferred";
    const std::string* best = nullptr;
    double best_return = 0;
    bool by_category = true;
    for (int pass = 0; pass < 2 && !best; ++pass) {
      by_category = pass == 0;
      for (const auto& id : heldout) {
        if (by_category && manifest.find(id)->category != role) continue;
        double sum = 0;
        for (double v : gt.at(id)) sum += v;
        if (!best || (high ? sum > best_return : sum < best_return)) best = &id, best_return = sum;
      }
    }
    ReportVideo v;
    v.role = role;
    v.id = *best;
    v.category = manifest.find(*best)->category;
    v.by_category = by_category;
    v.gt_return = best_return;
    v.curves.push_back({"gt", 0, gt.at(*best)});
    out.push_back(std::move(v));
  }
  return out;
}

ExperimentResult run_experiment(const ExperimentOptions& o) {
  // A schedule or validation fraction train_rapl / train_rlhf would refuse is refused before
  // any feature is computed.
  (void)resolved(o.rapl, o.last_stage);
  check_validation_fraction(o.rapl.validation_fraction);
  check_validation_fraction(o.rlhf.validation_fraction);
  auto backbone = load_backbone(o.backbone);
  const fs::path eval_dir = o.eval_data.empty() ? o.data : o.eval_data;
  const fs::path eval_demo_dir = o.eval_demos.empty() ? o.demos : o.eval_demos;
  {
    // The models are trained on the training dataset's frames: every other dataset has its size.
    const data::Manifest reference = data::read_manifest(o.data);
    for (const fs::path& d : {eval_dir, eval_demo_dir, o.demos})
      check_frame_size(data::read_manifest(d), d, reference, o.data.string());
  }
  const DatasetFeatures train = dataset_features(o.data, *backbone, o.progress);
  const DatasetFeatures eval = o.eval_data.empty() ? train : dataset_features(eval_dir, *backbone, o.progress);
  const DatasetFeatures demos = dataset_features(eval_demo_dir, *backbone, o.progress);
  const auto all_triplets = prefs::read_preferences(o.prefs);
  prefs::check_against(all_triplets, train.manifest, o.prefs);
  for (const auto& t : all_triplets)
    for (const auto* id : {&t.anchor, &t.closer, &t.farther})
      if (train.manifest.find(*id)->split != "train")
        throw std::runtime_error(o.prefs.string() + ": triplet shows held-out episode " + *id +
                                 "; held-out videos must never be used for training");

  std::vector<std::string> heldout, train_ids;
  for (const auto& e : eval.manifest.episodes)
    if (e.split == "heldout") heldout.push_back(e.id);
  for (const auto& e : train.manifest.episodes)
    if (e.split == "train") train_ids.push_back(e.id);
  if (heldout.empty()) throw std::runtime_error(eval_dir.string() + ": has no held-out episodes");
  const auto gt = read_gt_rewards(eval_dir, eval.manifest, heldout);
  const auto gt_train = read_gt_rewards(o.data, train.manifest, train_ids);
  std::vector<std::string> demo_ids;
  for (const auto& e : demos.manifest.episodes) demo_ids.push_back(e.id);
  const auto gt_demos = read_gt_rewards(eval_demo_dir, demos.manifest, demo_ids);

  prefs::SimulatedHumanOptions h;
  h.triplets = std::min<int>(o.heldout_triplets, static_cast<int>(heldout.size() * (heldout.size() - 1) * (heldout.size() - 2) / 6));
  h.seed = o.seed + 1000;
  h.include_heldout = true;
  // Only the evaluation set's held-out videos (ids of another dataset are other videos).
  for (const auto& e : eval.manifest.episodes)
    if (e.split != "heldout") h.exclude.insert(e.id);
  const auto heldout_triplets = prefs::simulate_human(eval.manifest, h);

  ExperimentResult result;
  result.heldout_videos = static_cast<int>(heldout.size());
  result.train_set = o.data.string();
  result.eval_set = eval_dir.string();
  const std::vector<torch::Tensor> demo_feats = demos.tensors();
  // RAPL trains against the training embodiment's demos (the videos it ranks: the demo-anchored
  // term, and the demo mean that re-centring starts from).
  const bool other_demos = eval_demo_dir != o.demos;
  if (other_demos) result.eval_demos = eval_demo_dir.string();
  const auto train_demos_for = [&](const std::vector<torch::Tensor>& eval_demos, bool maps) {
    if (!other_demos) return eval_demos;
    return dataset_features(o.demos, *backbone, o.progress, maps).tensors();
  };
  const std::vector<torch::Tensor> train_demo_feats = train_demos_for(demo_feats, false);
  // The last-stage variant's inputs: the same datasets as the last stage's input maps.
  DatasetFeatures train_maps, eval_maps;
  std::vector<torch::Tensor> demo_maps, train_demo_maps;
  if (o.last_stage) {
    train_maps = dataset_features(o.data, *backbone, o.progress, true);
    eval_maps = o.eval_data.empty() ? train_maps : dataset_features(eval_dir, *backbone, o.progress, true);
    demo_maps = dataset_features(eval_demo_dir, *backbone, o.progress, true).tensors();
    train_demo_maps = train_demos_for(demo_maps, true);
  }
  // A model as its reward is scored: re-centred on the reward's demos (a no-op for the training demos).
  const auto for_eval = [&](const RaplModel& m, const std::vector<torch::Tensor>& eval_demos) {
    return o.recentre ? recentred_on(m, eval_demos) : m; };
  result.videos = pick_report_videos(eval.manifest, heldout, gt);
  const auto add_curves = [&](const std::string& method, int triplets, const RewardFn& fn) {
    for (auto& v : result.videos) v.curves.push_back({method, triplets, fn(v.id, eval.at(v.id).features)});
  };
  // The representations' embeddings of demos, for the coupling figure.
  const auto embedded = [](const RaplModel& m, const std::vector<torch::Tensor>& xs) {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> out;
    for (const auto& x : xs) out.push_back(m.embed(x));
    return out;
  };
  const auto add_model_couplings = [&](const std::string& representation, int triplets, const RaplModel& m) {
    add_couplings(result.videos, representation, triplets, [&](const ReportVideo& v) {
      torch::NoGradGuard no_grad;
      return m.embed(eval.at(v.id).features); }, embedded(m, demo_feats), demo_ids, m.ot);
  };

  // Methods that use no preferences.
  result.rows.push_back(summarise("gt", 0, {score_method("gt", [&](const std::string& id, const torch::Tensor&) {
    return gt.at(id); }, eval, heldout, gt, heldout_triplets)}));
  RaplModel pre0 = pretrained_ot_model(train, o.rapl.epsilon > 0 ? TorchOtParams{o.rapl.epsilon, o.rapl.ot_iterations, 1e-6} : TorchOtParams{});
  pre0.demo_mean = demo_feature_mean(pre0, train_demo_feats);
  const RaplModel pre = for_eval(pre0, demo_feats);
  const RewardFn pre_reward = [&](const std::string&, const torch::Tensor& x) {
    return to_vector(ot_reward(pre, x, demo_feats, nullptr)); };
  result.rows.push_back(summarise("pretrained-ot", 0, {score_method("pretrained-ot", pre_reward, eval, heldout, gt, heldout_triplets)}));
  add_curves("pretrained-ot", 0, pre_reward);
  add_model_couplings("pretrained-ot", 0, pre);
  {
    TccTrainOptions tcc = o.tcc;
    tcc.seed = mix_seed(o.seed, 777);
    tcc.progress = o.progress;
    const TccModel model = train_tcc(demos, tcc);
    // As the paper: distance to the mean goal embedding in the 2D world (X-Magical), the OT
    // reward over TCC embeddings against the demos in the arm world.
    const bool arm = eval.manifest.world == "arm";
    std::vector<torch::Tensor> tcc_demos;
    if (arm)
      for (const auto& d : demo_feats) tcc_demos.push_back(model.embed(d).detach());
    const RewardFn tcc_reward = [&, arm](const std::string&, const torch::Tensor& x) {
      if (!arm) return to_vector(model.reward(x));
      torch::NoGradGuard no_grad;
      return to_vector(ot_reward_embedded(model.embed(x), tcc_demos, pre.ot)); };
    result.rows.push_back(summarise("tcc", 0, {score_method("tcc", tcc_reward, eval, heldout, gt, heldout_triplets)}));
    add_curves("tcc", 0, tcc_reward);
  }
  double lo = 1e300, hi = -1e300;
  for (const auto& [id, r] : gt_train)
    for (double v : r) lo = std::min(lo, v), hi = std::max(hi, v);
  std::vector<torch::Tensor> demo_oracle;
  for (const auto& id : demo_ids) demo_oracle.push_back(oracle_embedding(gt_demos.at(id), lo, hi));
  result.rows.push_back(summarise("ceiling:oracle-embedding-ot", 0, {score_method("ceiling:oracle-embedding-ot", [&](const std::string& id, const torch::Tensor&) {
    return to_vector(ot_reward_embedded(oracle_embedding(gt.at(id), lo, hi), demo_oracle, pre.ot)); }, eval, heldout, gt, heldout_triplets)}));
  add_couplings(result.videos, "ceiling:oracle-embedding-ot", 0, [&](const ReportVideo& v) {
    return oracle_embedding(gt.at(v.id), lo, hi); }, demo_oracle, demo_ids, pre.ot);
  const RewardFn probe = fit_linear_probe(train, train_ids, gt_train);
  result.rows.push_back(summarise("ceiling:linear-probe", 0, {score_method("ceiling:linear-probe", probe, eval, heldout, gt, heldout_triplets)}));

  // RAPL and RLHF over the sweep; the figures show the largest count, first seed.
  const int largest = o.triplet_counts.empty() ? 0 : *std::max_element(o.triplet_counts.begin(), o.triplet_counts.end());
  bool figures_done = false;
  // Progress counts triplets, not runs: a run (one count, one seed) costs about its triplet
  // count, so the ETA weighs the runs left by theirs.
  std::size_t work_total = 0, work_done = 0;
  for (int n : o.triplet_counts) work_total += static_cast<std::size_t>(n) * static_cast<std::size_t>(o.seeds);
  std::optional<cli::Progress> bar;
  if (o.progress) bar.emplace("eval", work_total, "triplets");
  int runs_done = 0;
  const int runs_total = static_cast<int>(o.triplet_counts.size()) * o.seeds;
  for (int n : o.triplet_counts) {
    if (n > static_cast<int>(all_triplets.size()))
      throw std::runtime_error(o.prefs.string() + " has " + std::to_string(all_triplets.size()) +
                               " triplets; the sweep asks for " + std::to_string(n));
    std::vector<MethodScore> rapl_scores, rlhf_scores, last_stage_scores;
    std::vector<RaplTrainHistory> rapl_histories, last_stage_histories;
    for (int s = 0; s < o.seeds; ++s) {
      const std::uint64_t seed = mix_seed(o.seed, static_cast<std::uint64_t>(n) * 1000 + s);
      Rng rng(seed);
      std::vector<prefs::Triplet> subset = all_triplets;
      for (std::size_t i = subset.size(); i > 1; --i) std::swap(subset[i - 1], subset[rng.below(i)]);
      subset.resize(static_cast<std::size_t>(n));
      RaplTrainOptions ro = o.rapl;
      ro.seed = seed;
      ro.progress = false;
      const RaplModel m = for_eval(train_rapl(train, subset, ro, &rapl_histories.emplace_back(), train_demo_feats), demo_feats);
      const RewardFn rapl_reward = [&](const std::string&, const torch::Tensor& x) {
        return to_vector(ot_reward(m, x, demo_feats, nullptr)); };
      rapl_scores.push_back(score_method("rapl", rapl_reward, eval, heldout, gt, heldout_triplets));
      const bool figures = n == largest && !figures_done;
      figures_done = figures_done || figures;
      if (figures) {
        add_curves("rapl", n, rapl_reward);
        add_model_couplings("rapl", n, m);
      }
      if (o.last_stage) {
        const RaplModel ls = for_eval(train_rapl(train_maps, subset, ro, &last_stage_histories.emplace_back(),
                                                 train_demo_maps, backbone.get()), demo_maps);
        const RewardFn ls_reward = [&](const std::string& id, const torch::Tensor&) {
          return to_vector(ot_reward(ls, eval_maps.at(id).features, demo_maps, nullptr)); };
        last_stage_scores.push_back(score_method("rapl-last-stage", ls_reward, eval, heldout, gt, heldout_triplets));
        if (figures) add_curves("rapl-last-stage", n, ls_reward);
      }
      RlhfTrainOptions lo_opts = o.rlhf;
      lo_opts.seed = seed;
      lo_opts.progress = false;
      const RlhfModel r = train_rlhf(train, subset, lo_opts);
      const RewardFn rlhf_reward = [&](const std::string&, const torch::Tensor& x) {
        torch::NoGradGuard no_grad;
        return to_vector(r.reward(x)); };
      rlhf_scores.push_back(score_method("rlhf", rlhf_reward, eval, heldout, gt, heldout_triplets));
      if (figures) add_curves("rlhf", n, rlhf_reward);
      ++runs_done;
      work_done += static_cast<std::size_t>(n);
      if (bar) {
        const auto rho = [](const char* method, const MethodScore& m) {
          char b[64];
          std::snprintf(b, sizeof b, "%s rho %.3f", method, m.rho_mean);
          return std::string(b);
        };
        std::string line = "eval  " + std::to_string(n) + " triplets, seed " + std::to_string(s + 1) + "/" +
                           std::to_string(o.seeds) + ", run " + std::to_string(runs_done) + "/" +
                           std::to_string(runs_total) + ": " + rho("rapl", rapl_scores.back());
        if (o.last_stage) line += ", " + rho("rapl-last-stage", last_stage_scores.back());
        bar->report(work_done, line + ", " + rho("rlhf", rlhf_scores.back()));
      }
    }
    result.rows.push_back(with_validation(summarise("rapl", n, rapl_scores), rapl_histories));
    if (o.last_stage)
      result.rows.push_back(with_validation(summarise("rapl-last-stage", n, last_stage_scores), last_stage_histories));
    result.rows.push_back(summarise("rlhf", n, rlhf_scores));
  }
  if (bar) bar->finish();
  for (auto& v : result.videos)  // the ceiling last, after the methods
    std::stable_partition(v.plans.begin(), v.plans.end(), [](const CouplingPlan& p) {
      return p.representation.rfind("ceiling:", 0) != 0; });
  return result;
}

void write_experiment_report(const ExperimentResult& r, const ExperimentOptions& o, const fs::path& out) {
  if (fs::exists(out)) throw std::runtime_error(out.string() + ": already exists; nothing was written");
  const fs::path tmp = io::temp_sibling(out);
  io::TempGuard guard(tmp);
  fs::create_directories(tmp);
  nlohmann::ordered_json j;
  j["train_set"] = r.train_set;
  j["eval_set"] = r.eval_set;
  j["heldout_videos"] = r.heldout_videos;
  j["seeds"] = o.seeds;
  j["validation_fraction"] = o.rapl.validation_fraction;
  j["rlhf_validation_fraction"] = o.rlhf.validation_fraction;
  j["epsilon"] = o.rapl.epsilon;
  j["embedding_dim"] = o.rapl.embedding_dim;
  j["rapl_loss_epsilon"] = o.rapl.loss_epsilon > 0 ? o.rapl.loss_epsilon : o.rapl.epsilon;
  j["rapl_demo_weight"] = o.rapl.demo_weight;
  j["rapl_demo_on_distance"] = o.rapl.demo_on_distance;
  j["rapl_frame_weight"] = o.rapl.frame_weight;
  j["rapl_far_anchor_weight"] = o.rapl.far_anchor_weight;
  j["rapl_time_weight"] = o.rapl.time_weight;
  const RaplTrainOptions head = resolved(o.rapl, false), stage = resolved(o.rapl, true);
  j["rapl_frame_stride"] = head.frame_stride;
  j["rapl_patience"] = head.patience;
  if (o.last_stage) {
    j["rapl_last_stage_frame_stride"] = stage.frame_stride;
    j["rapl_last_stage_patience"] = stage.patience;
    j["rapl_last_stage_learning_rate"] = o.rapl.last_stage_learning_rate;
  }
  j["rapl_time_window"] = o.rapl.time_window;
  if (!r.eval_demos.empty()) {
    j["eval_demos"] = r.eval_demos;
    j["recentred"] = o.recentre;
  }
  j["rows"] = nlohmann::ordered_json::array();
  for (const auto& row : r.rows) {
    nlohmann::ordered_json x = row_json(row);
    x["videos"] = row.per_seed.empty() ? 0 : row.per_seed.front().videos;
    x["skipped_constant_gt"] = row.per_seed.empty() ? 0 : row.per_seed.front().skipped;
    j["rows"].push_back(x);
  }
  j["figure_videos"] = nlohmann::ordered_json::array();
  for (const auto& v : r.videos) {
    nlohmann::ordered_json x;
    x["role"] = v.role;
    x["id"] = v.id;
    x["category"] = v.category;
    x["chosen_by"] = v.by_category ? "category" : "gt-return";
    x["gt_return"] = v.gt_return;
    for (const auto& c : v.curves)
      x["reward_curves"].push_back({{"method", c.method}, {"triplets", c.triplets}, {"reward", c.reward}});
    for (const auto& p : v.plans)
      x["coupling_plans"].push_back({{"representation", p.representation}, {"triplets", p.triplets},
                                     {"demo", p.demo}, {"total_cost", p.total_cost}, {"plan", p.plan}});
    j["figure_videos"].push_back(x);
  }
  io::write_file_atomic(tmp / "report.json", j.dump(2) + "\n");

  // Figures first, so report.md links only what exists.
  struct Figure { std::string file, alt, caption; };
  std::vector<Figure> figures;
  {
    const std::vector<report::Series> series = data_efficiency_series(r.rows);
    if (!series.empty()) {
      report::line_plot(tmp / "data-efficiency.png", {"Spearman rho vs number of triplets", "triplets", "mean per-video Spearman rho", 900, 500}, series);
      figures.push_back({"data-efficiency.png", "data efficiency",
                         "Mean per-video Spearman rho of RAPL and RLHF against the number of training triplets "
                         "(error bars: std over seeds); methods without preferences and the ceilings (dashed) are flat lines."});
    }
  }
  std::vector<report::Bar> bars;
  for (const auto& row : r.rows) {
    if (row.triplets != 0) {  // methods trained on triplets: their largest count only
      int largest = 0;
      for (const auto& other : r.rows)
        if (other.method == row.method) largest = std::max(largest, other.triplets);
      if (row.triplets != largest) continue;
    }
    bars.push_back({method_label(row.method, row.triplets), row.rho_mean, row.rho_std, method_color(row.method)});
  }
  if (!bars.empty()) {
    report::bar_plot(tmp / "rho-bars.png", {"Spearman rho per method (held-out videos)", "", "mean per-video Spearman rho", 900, 520}, bars);
    figures.push_back({"rho-bars.png", "rho per method",
                       "Mean per-video Spearman rho per method, RAPL and RLHF at their largest triplet count "
                       "(error bars: std over seeds, none for methods without seeds; grey: the ceilings, which use GT)."});
  }
  std::map<std::string, std::pair<double, double>> range;  // per method, over the figure videos
  for (const auto& v : r.videos)
    for (const auto& c : v.curves) {
      const auto it = range.try_emplace(method_label(c.method, c.triplets), 1e300, -1e300).first;
      for (double x : c.reward) it->second = {std::min(it->second.first, x), std::max(it->second.second, x)};
    }
  for (const auto& v : r.videos) {
    std::vector<report::Series> series;
    for (const auto& c : v.curves) {
      const auto [lo, hi] = range.at(method_label(c.method, c.triplets));
      report::Series s{method_label(c.method, c.triplets), {}, normalised(c.reward, lo, hi), {}, method_color(c.method)};
      for (std::size_t t = 0; t < s.y.size(); ++t) s.x.push_back(static_cast<double>(t));
      if (c.method == "gt") s.line_width = 3.5;
      s.dashed = c.method.rfind("ceiling:", 0) == 0;
      series.push_back(s);
    }
    char title[256];
    std::snprintf(title, sizeof title, "%s held-out video %s (%s, GT return %.3g): per-frame reward", v.role.c_str(),
                  v.id.c_str(), v.category.c_str(), v.gt_return);
    const std::string file = "reward-" + v.role + ".png";
    report::line_plot(tmp / file, {title, "frame", "reward, min-max normalised per method over both videos", 900, 500, false, -0.04, 1.04}, series);
    figures.push_back({file, "reward of the " + v.role + " video",
                       "Per-frame reward of the " + v.role + " held-out video `" + v.id + "` (" +
                       (v.by_category ? "category " + v.category : "no held-out video has category " + v.role +
                                                                       "; chosen by GT return") +
                       ", GT return " + short_number(v.gt_return) + ") under GT (black) and each method, "
                       "each min-max normalised to [0, 1] over both figure videos; trained methods at the largest triplet count, first seed."});
  }
  if (!r.videos.empty() && !r.videos.front().plans.empty()) {
    std::vector<report::HeatmapPanel> panels;
    const std::size_t columns = r.videos.front().plans.size();
    for (const auto& v : r.videos) {
      if (v.plans.size() != columns)
        throw std::invalid_argument("report: videos " + r.videos.front().id + " and " + v.id +
                                    " have plans for different representations");
      for (const auto& p : v.plans) {
        report::HeatmapPanel h{method_label(p.representation, p.triplets) + ": " + v.role + " " + v.id +
                                   " vs demo " + p.demo, p.plan};
        const double uniform = p.plan.empty() ? 1.0 : static_cast<double>(p.plan.size() * p.plan.front().size());
        for (auto& row : h.z)
          for (double& x : row) x *= uniform;
        panels.push_back(std::move(h));
      }
    }
    report::heatmap(tmp / "coupling.png", {"Entropic OT plans, relative to the uniform plan (1 = uniform)", "demo frame", "video frame",
                                           static_cast<int>(420 * columns + 80), static_cast<int>(400 * r.videos.size() + 60)},
                    panels, static_cast<int>(columns));
    std::string reps;
    for (const auto& p : r.videos.front().plans) reps += (reps.empty() ? "" : ", ") + method_label(p.representation, p.triplets);
    figures.push_back({"coupling.png", "OT couplings",
                       "One grid: the entropic OT plan (n m P, 1 = uniform; rows: video frames, columns: demo frames) "
                       "between each figure video (grid rows: preferred, disliked) and the expert demo closest to the "
                       "preferred video, per representation (grid columns: " + reps + "); each panel has its own colour scale."});
  }

  std::ofstream md(tmp / "report.md");
  md << "# RAPL evaluation\n\nTrained on `" << r.train_set << "`, scored on " << r.heldout_videos
     << " held-out videos of `" << r.eval_set << "`; " << o.seeds << " seeds, each holding back "
     << o.rapl.validation_fraction << " of its triplets for validation; eps = " << o.rapl.epsilon
     << ", embedding " << o.rapl.embedding_dim << "-d";
  if (o.rapl.loss_epsilon > 0 && o.rapl.loss_epsilon != o.rapl.epsilon) md << "; RAPL's loss at eps = " << o.rapl.loss_epsilon;
  if (o.rapl.demo_weight > 0)
    md << "; RAPL's demo-anchored term weighted " << o.rapl.demo_weight
       << (o.rapl.demo_on_distance ? " (on the distance)" : " (on returns)");
  else
    md << "; RAPL on the paper's loss alone (no demo-anchored term)";
  if (!r.eval_demos.empty())
    md << "; reward taken against `" << r.eval_demos << "`, "
       << (o.recentre ? "the OT methods re-centred on those demos" : "not re-centred");
  if (o.rapl.frame_weight > 0) md << "; RAPL's frame term weighted " << o.rapl.frame_weight;
  if (o.rapl.far_anchor_weight > 0) md << "; RAPL's far-anchor term weighted " << o.rapl.far_anchor_weight;
  if (o.rapl.time_weight > 0)
    md << "; RAPL's time-contrastive term weighted " << o.rapl.time_weight << " (window " << o.rapl.time_window << ")";
  const auto schedule = [&md](const char* method, const RaplTrainOptions& t) {
    md << "; " << method << " trained on " << (t.frame_stride > 1 ? "one frame in " + std::to_string(t.frame_stride) : std::string("every frame"))
       << (t.patience > 0 ? ", stopping after " + std::to_string(t.patience) + " epochs without a better validation loss" : "");
  };
  schedule("RAPL", head);
  if (o.last_stage) schedule("rapl-last-stage", stage);
  md << ".\n\n"
     << methods_table_md(r.rows);
  char line[320];
  // Per category of the held-out videos, in a fixed order (then any other category); the header
  // counts the videos with a rho (videos whose GT is constant have none).
  std::vector<std::string> categories;
  std::map<std::string, int> category_videos;
  for (const auto& row : r.rows)
    if (!row.per_seed.empty())
      for (const auto& [category, n] : row.per_seed.front().videos_by_category)
        category_videos[category] = std::max(category_videos[category], n);  // the rows that score the most
  for (const char* c : {"preferred", "disliked", "partial", "failure", "unknown"})
    if (category_videos.count(c)) categories.emplace_back(c);
  for (const auto& [category, n] : category_videos)
    if (std::find(categories.begin(), categories.end(), category) == categories.end()) categories.push_back(category);
  if (!categories.empty()) {
    md << "\nSpearman rho by category of the held-out videos (mean over seeds; videos per category in brackets):\n\n"
       << "| method | triplets |";
    for (const auto& c : categories) md << " " << c << " (" << category_videos.at(c) << ") |";
    md << "\n| --- | --- |";
    for (std::size_t i = 0; i < categories.size(); ++i) md << " --- |";
    md << "\n";
    for (const auto& row : r.rows) {
      md << "| " << row.method << " | " << (row.triplets ? std::to_string(row.triplets) : "-") << " |";
      for (const auto& c : categories) {
        const auto it = row.rho_by_category.find(c);
        if (it == row.rho_by_category.end()) {
          md << " - |";
        } else {
          std::snprintf(line, sizeof line, " %.3f |", it->second);
          md << line;
        }
      }
      md << "\n";
    }
  }
  md << "\nRows `ceiling:*` use ground truth and are not methods: they show what an OT reward with a "
        "perfect embedding, and a linear head on this backbone trained with per-frame labels, can reach.\n";
  if (!figures.empty()) md << "\n## Figures\n";
  for (const auto& f : figures) md << "\n![" << f.alt << "](" << f.file << ")\n\n" << f.caption << "\n";
  md.close();
  if (!md) throw std::runtime_error(out.string() + ": cannot write report.md");
  io::commit_directory(tmp, out, false);
  guard.release();
}

}  // namespace rapl::learn
