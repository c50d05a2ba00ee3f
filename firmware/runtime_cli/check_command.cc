// rapl-runtime check: the fidelity cross-check of an artifact against the trainer's float model.
// `rapl expected` writes, for some videos, the trainer's per-frame float embeddings, rewards,
// chosen demo and GT rewards; this command runs the same videos through the int8 pipeline and
// prints, per video and overall: embedding cosine (int8 vs float), Spearman rho between the
// runtime's end-of-episode rewards and the trainer's, the chosen demo, and rho against GT of both.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include "firmware/runtime_cli/commands.h"
#include "firmware/runtime_cli/runtime_support.h"
#include "shared/stats/rank_correlation.h"
#include "shared/stats/similarity.h"

namespace rapl::runtime_cli {
namespace {

struct CheckArgs {
  PipelineArgs pipeline;
  std::string expected;
  bool json = false;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

int run_check(const CheckArgs& args) {
  artifact::Artifact a;
  if (!load_artifact(args.pipeline.artifact_path, &a)) return kExitLoadError;
  auto pipeline = std::make_unique<reward::RewardPipeline>();
  if (!make_pipeline(a, args.pipeline, pipeline.get())) return kExitLoadError;
  nlohmann::json expected;
  try {
    std::ifstream in(args.expected);
    if (!in) {
      std::fprintf(stderr, "rapl-runtime: %s: cannot open\n", args.expected.c_str());
      return kExitLoadError;
    }
    expected = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rapl-runtime: %s: not valid JSON (%s)\n", args.expected.c_str(), e.what());
    return kExitLoadError;
  }
  reward::RewardPipeline& p = *pipeline;
  if (!expected.is_object()) {
    std::fprintf(stderr, "rapl-runtime: %s: not a `rapl expected` file (no JSON object)\n", args.expected.c_str());
    return kExitLoadError;
  }
  if (expected.contains("epsilon") && expected["epsilon"].is_number() &&
      std::fabs(expected["epsilon"].get<double>() - a.ot.epsilon) > 1e-12) {
    std::fprintf(stderr, "rapl-runtime: %s: epsilon %g differs from the artifact's %g (another model?)\n",
                 args.expected.c_str(), expected["epsilon"].get<double>(), a.ot.epsilon);
    return kExitLoadError;
  }
  if (!expected.contains("episodes") || !expected["episodes"].is_array() ||
      expected.value("embedding_dim", -1) != p.embedding_dim()) {
    std::fprintf(stderr, "rapl-runtime: %s: no episodes, or embedding_dim %d differs from the artifact's %d\n",
                 args.expected.c_str(), expected.value("embedding_dim", -1), p.embedding_dim());
    return kExitLoadError;
  }
  if (!args.json) {
    std::printf("artifact  %s: %s\n", args.pipeline.artifact_path.c_str(), describe_pipeline(p).c_str());
    std::printf("%-10s %6s %10s %10s %10s %9s %9s %10s\n", "episode", "frames", "cos_mean", "cos_min",
                "rho_float", "demo_i8", "demo_fp", "gt_rho_i8/fp");
  }
  std::vector<double> all_cos, rho_vs_float, gt_rho_int8, gt_rho_float;
  double min_cos = 1.0;
  int same_demo = 0, episodes = 0;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& ep : expected["episodes"]) {
    const std::string id = ep.value("id", "?");
    SourceArgs s;
    s.video = ep.value("video", "");
    std::unique_ptr<frames::FrameSource> src = open_source(s);
    if (!src) return kExitLoadError;
    p.reset();
    frames::CapturedFrame f;
    std::vector<int> accepted;  // source frame index of each accepted frame
    long index = 0;
    while (src->next(&f) == frames::SourceStatus::kOk) {
      if (p.push_frame(f.view()).status == reward::FrameStatus::kOk) accepted.push_back(static_cast<int>(index));
      ++index;
    }
    if (!ep.contains("embedding") || !ep["embedding"].is_array() || !ep.contains("reward") || !ep["reward"].is_array()) {
      std::fprintf(stderr, "rapl-runtime: %s: episode %s: no 'embedding' or 'reward' array\n", args.expected.c_str(), id.c_str());
      return kExitLoadError;
    }
    const auto& emb = ep["embedding"];
    std::vector<double> float_reward, float_costs;
    std::vector<std::vector<double>> want;
    try {
      float_reward = ep["reward"].get<std::vector<double>>();
      want = emb.get<std::vector<std::vector<double>>>();
      // The trainer's total cost against every demo (files written before 2026-12-23 have none).
      if (ep.contains("demo_costs")) float_costs = ep["demo_costs"].get<std::vector<double>>();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rapl-runtime: %s: episode %s: %s\n", args.expected.c_str(), id.c_str(), e.what());
      return kExitLoadError;
    }
    for (std::size_t t = 0; t < want.size(); ++t) {
      if (want[t].size() != static_cast<std::size_t>(p.embedding_dim())) {
        std::fprintf(stderr, "rapl-runtime: %s: episode %s: embedding of frame %zu has %zu values, the artifact %d\n",
                     args.expected.c_str(), id.c_str(), t, want[t].size(), p.embedding_dim());
        return kExitLoadError;
      }
    }
    if (!float_costs.empty() && float_costs.size() != static_cast<std::size_t>(p.demo_count())) {
      std::fprintf(stderr, "rapl-runtime: %s: episode %s: %zu demo costs, the artifact has %d demos\n",
                   args.expected.c_str(), id.c_str(), float_costs.size(), p.demo_count());
      return kExitLoadError;
    }
    if (want.empty() || float_reward.size() != want.size()) {
      std::fprintf(stderr, "rapl-runtime: %s: episode %s: %zu embeddings and %zu rewards\n", args.expected.c_str(),
                   id.c_str(), want.size(), float_reward.size());
      return kExitLoadError;
    }
    if (static_cast<std::size_t>(index) != emb.size() || accepted.size() != emb.size()) {
      std::fprintf(stderr, "rapl-runtime: %s: episode %s: %ld frames decoded, %zu accepted, %zu expected\n",
                   args.expected.c_str(), id.c_str(), index, accepted.size(), emb.size());
      return kExitSourceError;
    }
    const int n = p.frame_count();
    std::vector<double> cos(n), final_rewards(n);
    for (int t = 0; t < n; ++t) {
      cos[t] = stats::cosine_similarity(p.embedding(t), want[static_cast<std::size_t>(t)]);
      min_cos = std::min(min_cos, cos[t]);
      all_cos.push_back(cos[t]);
    }
    if (p.episode_rewards(final_rewards) != reward::FrameStatus::kOk) {
      std::fprintf(stderr, "rapl-runtime: episode %s: no end-of-episode rewards\n", id.c_str());
      return kExitSourceError;
    }
    const stats::Correlation rf = stats::spearman_rho(final_rewards, float_reward);
    if (rf.status == stats::StatsStatus::kOk) rho_vs_float.push_back(rf.value);
    double gi = NAN, gf = NAN;
    if (ep.contains("gt")) {
      const std::vector<double> gt = ep["gt"].get<std::vector<double>>();
      const stats::Correlation ci = stats::spearman_rho(final_rewards, gt), cf = stats::spearman_rho(float_reward, gt);
      if (ci.status == stats::StatsStatus::kOk && cf.status == stats::StatsStatus::kOk) {
        gi = ci.value, gf = cf.value;
        gt_rho_int8.push_back(gi);
        gt_rho_float.push_back(gf);
      }
    }
    const int demo_fp = ep.value("demo", -1), demo_i8 = p.closest_demo();
    same_demo += demo_i8 == demo_fp;
    ++episodes;
    const double cm = mean(cos);
    const double cmin = *std::min_element(cos.begin(), cos.end());
    // Where the two choose different demos, both demos' total costs under each model tell a near
    // tie (the trainer's gap within the int8 encoder's error) from a fault.
    const bool differs = demo_i8 != demo_fp && demo_fp >= 0 && demo_fp < p.demo_count() && demo_i8 >= 0 &&
                         !float_costs.empty();
    double gap_percent = NAN;
    if (differs) gap_percent = 100.0 * (float_costs[demo_i8] - float_costs[demo_fp]) / float_costs[demo_fp];
    if (args.json) {
      nlohmann::ordered_json row = {
          {"id", id}, {"frames", n}, {"cosine_mean", cm}, {"cosine_min", cmin},
          {"rho_vs_float", rf.status == stats::StatsStatus::kOk ? nlohmann::ordered_json(rf.value) : nullptr},
          {"demo_int8", demo_i8}, {"demo_float", demo_fp},
          {"gt_rho_int8", std::isfinite(gi) ? nlohmann::ordered_json(gi) : nullptr},
          {"gt_rho_float", std::isfinite(gf) ? nlohmann::ordered_json(gf) : nullptr}};
      if (differs) {
        row["float_costs"] = {float_costs[demo_fp], float_costs[demo_i8]};
        row["int8_costs"] = {p.total_cost(demo_fp), p.total_cost(demo_i8)};
        row["float_gap_percent"] = gap_percent;
      }
      rows.push_back(std::move(row));
    } else {
      std::printf("%-10s %6d %10.5f %10.5f %10.4f %9d %9d %6.3f/%.3f\n", id.c_str(), n, cm, cmin, rf.value, demo_i8,
                  demo_fp, gi, gf);
      if (differs)
        std::printf("%-10s demos %d (trainer) / %d (runtime): trainer's total costs %.5f / %.5f (%+.3f %%), "
                    "runtime's %.5f / %.5f\n",
                    "", demo_fp, demo_i8, float_costs[demo_fp], float_costs[demo_i8], gap_percent,
                    static_cast<double>(p.total_cost(demo_fp)), static_cast<double>(p.total_cost(demo_i8)));
    }
  }
  if (episodes == 0) {
    std::fprintf(stderr, "rapl-runtime: %s: no episodes\n", args.expected.c_str());
    return kExitLoadError;
  }
  const double rho_min = rho_vs_float.empty() ? NAN : *std::min_element(rho_vs_float.begin(), rho_vs_float.end());
  if (args.json) {
    nlohmann::ordered_json j;
    j["episodes"] = rows;
    j["cosine_mean"] = mean(all_cos);
    j["cosine_min"] = min_cos;
    j["rho_vs_float_mean"] = mean(rho_vs_float);
    j["rho_vs_float_min"] = rho_min;
    j["same_demo"] = same_demo;
    j["gt_rho_int8_mean"] = mean(gt_rho_int8);
    j["gt_rho_float_mean"] = mean(gt_rho_float);
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("summary   %d episodes, %zu frames: embedding cosine int8 vs float mean %.5f (min %.5f); "
                "Spearman rho runtime vs trainer reward mean %.4f (min %.4f); same demo %d/%d; "
                "rho vs GT int8 %.4f, float %.4f (difference %.4f)\n",
                episodes, all_cos.size(), mean(all_cos), min_cos, mean(rho_vs_float), rho_min, same_demo, episodes,
                mean(gt_rho_int8), mean(gt_rho_float), mean(gt_rho_int8) - mean(gt_rho_float));
  }
  return 0;
}

}  // namespace

void add_check_command(CLI::App& app, int* status) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check", "fidelity of an artifact against the trainer's float model (rapl expected output)");
  add_pipeline_options(cmd, &args->pipeline);
  cmd->add_option("--expected", args->expected, "JSON written by `rapl expected`")->required();
  cmd->add_flag("--json", args->json, "one JSON object instead of a table");
  cmd->callback([args, status] { *status = run_check(*args); });
}

}  // namespace rapl::runtime_cli
