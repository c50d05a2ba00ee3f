// rapl export | inspect | expected
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

#include "shared/artifact/artifact.h"
#include "trainer/cli/commands.h"
#include "trainer/data/dataset.h"
#include "trainer/export/export.h"
#include "trainer/graph/graph_backbone.h"
#include "trainer/io/atomic_file.h"
#include "trainer/learn/evaluate.h"
#include "trainer/learn/features.h"
#include "trainer/learn/rapl_model.h"

namespace rapl::cli {
namespace fs = std::filesystem;

void add_export_commands(CLI::App& app, int* /*status*/) {
  auto o = std::make_shared<exporting::ExportOptions>();
  auto method = std::make_shared<std::string>("minmax");
  auto quiet = std::make_shared<bool>(false);
  CLI::App* ex = app.add_subcommand("export", "write the robot's int8 artifact (.rapl) from a trained model and expert demos");
  ex->add_option("--model", o->model, "model file (rapl train output)")->required();
  ex->add_option("--demos", o->demos, "dataset of expert demonstrations (the reference set)")->required();
  ex->add_option("--calib-data", o->calib_data, "dataset whose frames calibrate activation ranges")->required();
  ex->add_option("--out", o->out, "artifact to write (.rapl; replaced atomically)")->required();
  ex->add_option("--backbone", o->backbone, "backbone file (default: the one the model names)");
  ex->add_option("--calib-frames", o->calib_frames, "calibration frames")->capture_default_str();
  ex->add_option("--calibration", *method, "range method: minmax, percentile")->capture_default_str();
  ex->add_option("--percentile", o->percentile, "percentile of the percentile method")->capture_default_str();
  ex->add_option("--max-frames", o->max_frames, "runtime episode capacity (0: twice the longest demo)")->capture_default_str();
  ex->add_option("--seed", o->seed, "seed of the calibration frame choice")->capture_default_str();
  ex->add_flag("--recentre", o->recentre, kRecentreHelp);
  ex->add_flag("-q,--quiet", *quiet, "no progress line");
  ex->callback([o, method, quiet] {
    o->method = exporting::parse_calibration_method(*method);
    o->progress = !*quiet;
    const exporting::ExportReport r = exporting::export_artifact(*o);
    const auto& a = r.artifact;
    std::size_t frames = 0;
    for (auto l : a.references.lengths) frames += l;
    std::printf("wrote %s: %zu bytes, %zu ops, %zu weight bytes, %zu demos (%zu frames, %u-d), eps %g\n",
                o->out.c_str(), r.artifact_bytes, a.graph.ops.size(), a.graph.weights.size(),
                a.references.lengths.size(), frames, a.references.dim, a.ot.epsilon);
    std::printf("calibration: %s on %d frames; float graph vs trainer embedding: min cosine %.6f; "
                "int8 references vs float: min cosine %.6f\n",
                exporting::to_string(o->method), r.calib_frames, r.graph_min_cosine,
                r.reference_quantization_min_cosine);
  });

  auto path = std::make_shared<fs::path>();
  CLI::App* inspect = app.add_subcommand("inspect", "print what is in a .rapl artifact");
  inspect->add_option("artifact", *path, "artifact file")->required();
  inspect->callback([path] {
    artifact::Artifact a;
    const artifact::ReadError e = artifact::read_artifact_file(path->string(), &a);
    if (!e.ok()) throw std::runtime_error(path->string() + ": " + artifact::to_string(e.status) + ": " + e.message);
    std::fputs(artifact::describe_artifact(a).c_str(), stdout);
  });

  struct ExpectedArgs {
    fs::path model, demos, data, backbone, out;
    int episodes = 20;
    std::string split = "heldout";
    bool recentre = false;
  };
  auto x = std::make_shared<ExpectedArgs>();
  CLI::App* expected = app.add_subcommand(
      "expected", "the trainer's float embeddings and rewards of videos, for rapl-runtime check");
  expected->add_option("--model", x->model, "model file")->required();
  expected->add_option("--demos", x->demos, "dataset of expert demonstrations")->required();
  expected->add_option("--data", x->data, "dataset whose videos are scored")->required();
  expected->add_option("--out", x->out, "JSON file to write (replaced atomically)")->required();
  expected->add_option("--episodes", x->episodes, "episodes (first N of the split)")->capture_default_str();
  expected->add_option("--split", x->split, "heldout, train or all")->capture_default_str();
  expected->add_option("--backbone", x->backbone, "backbone file (default: the one the model names)");
  expected->add_flag("--recentre", x->recentre, kRecentreHelp);
  expected->callback([x] {
    const learn::RaplModel loaded = learn::load_model(x->model);
    auto backbone = graph::load_backbone_any(x->backbone.empty() ? fs::path(loaded.backbone_file) : x->backbone);
    const auto demos = learn::model_features(loaded, x->demos, *backbone);
    const std::vector<torch::Tensor> demo_features = demos.tensors();
    std::vector<torch::Tensor> demo_embeddings;
    const learn::RaplModel model = x->recentre ? learn::recentred_on(loaded, demo_features) : loaded;
    for (const auto& f : demo_features) demo_embeddings.push_back(model.embed(f).detach());
    const auto data = learn::model_features(model, x->data, *backbone);
    nlohmann::json out;
    out["model"] = fs::absolute(x->model).string();
    out["method"] = model.method;
    out["embedding_dim"] = model.embedding_dim();
    out["epsilon"] = model.ot.epsilon;
    out["episodes"] = nlohmann::json::array();
    int n = 0;
    for (const auto& ep : data.manifest.episodes) {
      if (n >= x->episodes) break;
      if (x->split != "all" && ep.split != x->split) continue;
      ++n;
      torch::NoGradGuard ng;
      const torch::Tensor emb = model.embed(data.at(ep.id).features).contiguous();
      int demo = -1;
      std::vector<double> demo_costs;
      const torch::Tensor rew = learn::ot_reward_embedded(emb, demo_embeddings, model.ot, &demo, &demo_costs);
      nlohmann::json e;
      e["id"] = ep.id;
      e["video"] = fs::absolute(x->data / ep.video).string();
      e["demo"] = demo;
      e["demo_costs"] = demo_costs;
      e["reward"] = std::vector<double>(rew.data_ptr<float>(), rew.data_ptr<float>() + rew.numel());
      std::vector<std::vector<float>> rows;
      for (long t = 0; t < emb.size(0); ++t) {
        const torch::Tensor r = emb[t].contiguous();
        rows.emplace_back(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
      }
      e["embedding"] = rows;
      if (!ep.states.empty()) {
        std::vector<double> gt;
        for (const auto& f : data::read_states(x->data / ep.states, data.manifest.state_names.size())) gt.push_back(f.reward);
        e["gt"] = gt;
      }
      out["episodes"].push_back(std::move(e));
    }
    if (n == 0) throw std::runtime_error(x->data.string() + ": no episodes in split '" + x->split + "'");
    io::write_file_atomic(x->out, out.dump() + "\n");
    std::printf("wrote %s: %d episodes of %s\n", x->out.c_str(), n, x->data.c_str());
  });
}

}  // namespace rapl::cli
