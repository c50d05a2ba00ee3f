// rapl pretrain | features
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "trainer/cli/commands.h"
#include "trainer/data/dataset.h"
#include "trainer/graph/graph_backbone.h"
#include "trainer/learn/experiment.h"
#include "trainer/learn/features.h"
#include "trainer/learn/pretrain.h"
#include "trainer/learn/rapl_model.h"
#include "trainer/learn/runs_report.h"
#include "trainer/prefs/preferences.h"
#include "trainer/report/plot.h"

namespace rapl::cli {
namespace fs = std::filesystem;

namespace {
std::string fmt_weight(double w) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", w);
  return s;
}

// RAPL's head trains on many small tensors, where libtorch's second intra-op thread costs more
// than it gives (docs/benchmarks.md: 150 avoid triplets, 53.9 s on one thread, 71.1 s on two).
constexpr const char* kThreadsHelp = "intra-op threads (1 is fastest here; results are deterministic per thread count)";
// The backbone shipped with the repo (docs/reward-learning.md, "Backbones"), the default of the
// commands that read one; its absolute path in the source tree this binary was built from.
constexpr const char* kShippedBackbone = RAPL_SHIPPED_BACKBONE;
constexpr const char* kBackboneHelp = "frozen backbone file (default: the shipped small-resnet.pt)";
constexpr const char* kValHelp =
    "fraction of the triplets held back for validation (best-epoch selection), in [0, 1); at least one is held back";
constexpr const char* kFrameStrideHelp =
    "training steps see every k-th frame of each video and demo, from a random offset; validation and the reward use "
    "all (0: 1 for the head alone, 3 with --last-stage unless --time-weight is set)";
constexpr const char* kPatienceHelp =
    "stop after this many epochs without a better validation loss (0: every epoch; -1: 0 for the head alone, 10 with "
    "--last-stage)";
}  // namespace

void add_learn_commands(CLI::App& app, int* /*status*/) {
  auto o = std::make_shared<learn::PretrainOptions>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* pretrain = app.add_subcommand(
      "pretrain", "self-supervised pre-training of a backbone on unlabeled frames (no labels used)");
  pretrain->add_option("--data", o->datasets, "dataset folders (repeat --data)")->required();
  pretrain->add_option("--backbone", o->topology, "topology: small-resnet, small-resnet-grid2 (a 2x2 grid readout, 512-d), small-resnet-wide (widths 16-32-96-192, 192-d), resnet18")->capture_default_str();
  pretrain->add_option("--steps", o->steps, "optimisation steps")->capture_default_str();
  pretrain->add_option("--batch", o->batch, "positive pairs per step")->capture_default_str();
  pretrain->add_option("--lr", o->learning_rate, "Adam learning rate")->capture_default_str();
  pretrain->add_option("--temperature", o->temperature, "InfoNCE temperature")->capture_default_str();
  pretrain->add_option("--max-offset", o->max_offset, "frames apart a positive pair may be")->capture_default_str();
  pretrain->add_option("--shift", o->augmentation.shift_pixels, "max random shift (pixels) of the augmentation")
      ->capture_default_str();
  pretrain->add_option("--colour-gain", o->augmentation.colour_gain,
                       "per-channel colour gains of the augmentation, uniform in [1 - it, 1 + it] (0: off)")
      ->capture_default_str();
  pretrain->add_option("--grayscale", o->augmentation.grayscale, "probability that the augmentation turns an image grey (0: off)")
      ->capture_default_str();
  pretrain->add_option("--same-video", o->same_video,
                       "anchors per video in a batch, >= 2*max-offset+1 frames apart (hard negatives)")
      ->capture_default_str();
  pretrain->add_option("--data-weight", o->dataset_weights,
                       "sampling weight of each --data folder, in order (default: every video equally likely)");
  pretrain->add_flag("--cosine", o->cosine, "cosine learning-rate decay to 0 (default: constant)");
  pretrain->add_option("--order-weight", o->order_weight,
                       "weight of the temporal-order term: an anchor's features nearer to its video's anchors "
                       "nearer in time (0: off; needs --same-video >= 3 or --order-frames)")
      ->capture_default_str();
  pretrain->add_option("--order-temperature", o->order_temperature, "temperature of the temporal-order term")
      ->capture_default_str();
  pretrain->add_option("--grouped-anchors", o->grouped_anchors,
                       "how many of the batch's anchors --same-video draws in groups; the rest one per video "
                       "(0: all)")
      ->capture_default_str();
  auto* order_frames = pretrain->add_option("--order-frames", o->order_frames,
                       "frames per step for the temporal-order term alone, in groups of --order-group per video; "
                       "InfoNCE does not read them (0: the term reads the --same-video groups)")
      ->capture_default_str();
  pretrain->add_option("--order-group", o->order_group, "frames per video of the --order-frames set")
      ->capture_default_str()
      ->needs(order_frames);
  pretrain->add_flag("--order-on-projection", o->order_on_projection,
                     "the temporal-order term reads InfoNCE's projection, not the backbone's features");
  pretrain->add_flag("--mask-same-video", o->mask_same_video,
                     "InfoNCE does not use frames of an anchor's own video as its negatives (with --same-video > 1)");
  pretrain->add_option("--seed", o->seed, "seed")->capture_default_str();
  pretrain->add_option("--threads", o->threads, "intra-op threads")->capture_default_str();
  pretrain->add_option("--out", o->out, "backbone file to write (must not exist)")->required();
  pretrain->add_flag("-q,--quiet", *quiet, "no progress line");
  pretrain->callback([o, quiet] {
    o->progress = !*quiet;
    const auto r = learn::pretrain(*o);
    const auto last_mean = [](const std::vector<double>& v) {  // of the last 50 values (v not empty)
      const std::size_t n = std::min<std::size_t>(50, v.size());
      return std::accumulate(v.end() - static_cast<long>(n), v.end(), 0.0) / static_cast<double>(n);
    };
    std::printf("wrote %s: %s pre-trained on %zu unlabeled frames, %d steps, loss %.4f -> %.4f\n",
                o->out.c_str(), o->topology.c_str(), r.frames, o->steps, r.loss.front(), last_mean(r.loss));
    const char* label = o->order_weight > 0 ? "InfoNCE + order-weight x temporal-order loss" : "InfoNCE loss";
    std::vector<report::Series> series{{label, {}, r.loss, {}}};
    for (std::size_t i = 0; i < r.loss.size(); ++i) series[0].x.push_back(static_cast<double>(i));
    if (!r.order_loss.empty()) {  // the term alone, at the steps where it was defined
      report::Series order{"temporal-order term (before its weight)", {}, {}, {}};
      for (std::size_t i = 0; i < r.order_loss.size(); ++i)
        if (std::isfinite(r.order_loss[i])) {
          order.x.push_back(static_cast<double>(i));
          order.y.push_back(r.order_loss[i]);
        }
      if (!order.y.empty()) {
        std::printf("temporal-order term %.4f -> %.4f (%zu of %zu steps had one)\n", order.y.front(),
                    last_mean(order.y), order.y.size(), r.order_loss.size());
        series.push_back(std::move(order));
      }
    }
    fs::path png = o->out;
    png += ".loss.png";
    report::line_plot(png, {"rapl pretrain: " + o->topology, "step", "loss"}, series);
    std::printf("wrote %s\n", png.c_str());
  });

  struct ConvertArgs {
    fs::path backbone, out;
    std::string topology;
  };
  auto cv = std::make_shared<ConvertArgs>();
  CLI::App* backbone_cmd = app.add_subcommand("backbone", "backbone files");
  backbone_cmd->require_subcommand(1);
  CLI::App* convert = backbone_cmd->add_subcommand(
      "convert", "the same weights under another topology with the same tensors (small-resnet <-> small-resnet-grid2)");
  convert->add_option("--backbone", cv->backbone, "backbone file to read")->required();
  convert->add_option("--topology", cv->topology, "topology to write: small-resnet, small-resnet-grid2")->required();
  convert->add_option("--out", cv->out, "backbone file to write (must not exist)")->required();
  convert->callback([cv] {
    if (fs::exists(cv->out)) throw std::runtime_error(cv->out.string() + ": already exists; nothing was written");
    auto in = learn::load_backbone(cv->backbone);
    std::shared_ptr<learn::Backbone> out;
    try {
      out = learn::with_topology(*in, cv->topology);
    } catch (const std::runtime_error& e) {  // the file's tensors do not fit (an unknown topology is not the file's fault)
      throw std::runtime_error(cv->backbone.string() + ": " + e.what());
    }
    learn::save_backbone(*out, cv->out);
    std::printf("wrote %s: %s (%d-d features), the weights of %s (%s)\n", cv->out.c_str(), out->topology().c_str(),
                out->feature_dim(), cv->backbone.c_str(), in->topology().c_str());
  });

  auto data = std::make_shared<std::vector<fs::path>>();
  auto backbone_file = std::make_shared<fs::path>();
  CLI::App* features = app.add_subcommand("features", "compute (and cache) backbone features of datasets");
  features->add_option("--data", *data, "dataset folders (repeat --data)")->required();
  *backbone_file = kShippedBackbone;
  features->add_option("--backbone", *backbone_file, kBackboneHelp);
  auto maps = std::make_shared<bool>(false);
  features->add_flag("--last-stage", *maps,
                     "cache the last stage's input maps instead (what --last-stage training and eval read)");
  features->callback([data, backbone_file, maps] {
    auto backbone = graph::load_backbone_any(*backbone_file);
    for (const auto& dir : *data) {
      const auto f = learn::dataset_features(dir, *backbone, true, *maps);
      const std::string what = f.last_stage_input ? std::to_string(f.map_shape.at(0)) + "x" + std::to_string(f.map_shape.at(1)) +
                                                        "x" + std::to_string(f.map_shape.at(2)) + " " + f.topology +
                                                        " last-stage input maps"
                                                  : std::to_string(f.dim) + "-d " + f.topology + " features";
      std::printf("%s: %zu episodes, %s (%zu frames computed, the rest cached)\n", dir.c_str(), f.episodes.size(),
                  what.c_str(), f.computed_frames);
    }
  });

  struct TrainArgs {
    fs::path data, prefs, backbone, out, demos;
    learn::RaplTrainOptions options;
    int threads = 1;
    bool last_stage = false;
    bool quiet = false;
  };
  auto t = std::make_shared<TrainArgs>();
  CLI::App* train = app.add_subcommand("train", "train a reward model");
  train->require_subcommand(1);
  CLI::App* rapl_cmd = train->add_subcommand("rapl", "RAPL: align the embedding with ranked triplets");
  rapl_cmd->add_option("--data", t->data, "dataset the preferences refer to")->required();
  rapl_cmd->add_option("--prefs", t->prefs, "preference JSONL")->required();
  t->backbone = kShippedBackbone;
  rapl_cmd->add_option("--backbone", t->backbone, kBackboneHelp);
  rapl_cmd->add_option("--out", t->out, "model file to write (must not exist)")->required();
  rapl_cmd->add_option("--dim", t->options.embedding_dim, "embedding dimension")->capture_default_str();
  rapl_cmd->add_option("--epsilon", t->options.epsilon, "Sinkhorn entropic regularisation")->capture_default_str();
  rapl_cmd->add_option("--loss-epsilon", t->options.loss_epsilon, "epsilon of the training loss (0: --epsilon)")->capture_default_str();
  rapl_cmd->add_option("--lr", t->options.learning_rate, "Adam learning rate")->capture_default_str();
  rapl_cmd->add_option("--batch", t->options.batch, "triplets per step")->capture_default_str();
  rapl_cmd->add_option("--epochs", t->options.epochs, "epochs")->capture_default_str();
  rapl_cmd->add_option("--val", t->options.validation_fraction, kValHelp)->capture_default_str();
  rapl_cmd->add_option("--anchor", t->options.anchor_weight, "pull towards the PCA initialisation")->capture_default_str();
  rapl_cmd->add_option("--frame-weight", t->options.frame_weight,
                       "weight of the term keeping each video's frame-to-frame costs at the PCA start's")
      ->capture_default_str();
  rapl_cmd->add_option("--far-anchor-weight", t->options.far_anchor_weight,
                       "weight of the triplet read from its other end: the worst video nearer the middle one "
                       "than the best")
      ->capture_default_str();
  rapl_cmd->add_option("--time-weight", t->options.time_weight,
                       "weight of the time-contrastive term: each frame's neighbours in its own video are its positives")
      ->capture_default_str();
  rapl_cmd->add_option("--time-window", t->options.time_window, "frames either side that count as neighbours")
      ->capture_default_str();
  rapl_cmd->add_option("--demos", t->demos, "expert demos (needed unless --demo-weight 0)");
  rapl_cmd->add_option("--demo-weight", t->options.demo_weight,
                       "weight of the demo-anchored term: the triplets' orderings with the closest demo as anchor "
                       "(0: the paper's loss alone)")
      ->capture_default_str();
  rapl_cmd->add_flag("--demo-distance", t->options.demo_on_distance,
                     "demo-anchored term on the distance to the closest demo instead of the reward's return");
  rapl_cmd->add_flag("--last-stage", t->last_stage,
                     "also train the backbone's last stage (the rapl-last-stage variant, on cached last-stage input maps)");
  rapl_cmd->add_option("--last-stage-lr", t->options.last_stage_learning_rate, "Adam learning rate of the last stage")
      ->capture_default_str();
  rapl_cmd->add_option("--frame-stride", t->options.frame_stride, kFrameStrideHelp)->check(CLI::Range(0, 1000))->capture_default_str();
  rapl_cmd->add_option("--patience", t->options.patience, kPatienceHelp)->check(CLI::Range(-1, 100000))->capture_default_str();
  rapl_cmd->add_option("--seed", t->options.seed, "seed")->capture_default_str();
  rapl_cmd->add_option("--threads", t->threads, kThreadsHelp)->check(CLI::Range(1, 256))->capture_default_str();
  rapl_cmd->add_flag("-q,--quiet", t->quiet, "no progress line");
  rapl_cmd->callback([t] {
    if (fs::exists(t->out)) throw std::runtime_error(t->out.string() + ": already exists; nothing was written");
    if (t->options.demo_weight > 0 && t->demos.empty())
      throw std::runtime_error("the loss's demo-anchored term (--demo-weight " + fmt_weight(t->options.demo_weight) +
                               ") needs --demos, the expert demos the reward is taken against; "
                               "--demo-weight 0 trains on the paper's loss alone");
    learn::check_validation_fraction(t->options.validation_fraction);  // before any feature is computed
    t->options.progress = !t->quiet;
    torch::set_num_threads(t->threads);
    auto backbone = graph::load_backbone_any(t->backbone);
    const auto features = learn::dataset_features(t->data, *backbone, !t->quiet, t->last_stage);
    const auto triplets = prefs::read_preferences(t->prefs);
    prefs::check_against(triplets, features.manifest, t->prefs);
    learn::RaplTrainHistory h;
    std::vector<torch::Tensor> demo_features;
    if (!t->demos.empty()) {
      learn::check_frame_size(data::read_manifest(t->demos), t->demos, features.manifest, t->data.string());
      demo_features = learn::dataset_features(t->demos, *backbone, !t->quiet, t->last_stage).tensors();
    }
    learn::RaplModel model = learn::train_rapl(features, triplets, t->options, &h, demo_features, backbone.get());
    model.backbone_file = t->backbone.string();
    learn::save_model(model, t->out);
    std::printf("wrote %s: %zu training / %zu validation triplets, best epoch %d of %d, "
                "validation loss %.4f, validation accuracy %.3f\n",
                t->out.c_str(), h.train_triplets, h.val_triplets, h.best_epoch + 1, h.epochs_run,
                h.val_loss[h.best_epoch], h.val_accuracy[h.best_epoch]);
    if (!h.val_return_accuracy.empty())
      std::printf("validation return accuracy %.3f (closer video's OT reward return above the farther's)\n",
                  h.val_return_accuracy[h.best_epoch]);
    const learn::RaplTrainOptions used = learn::resolved(t->options, t->last_stage);
    if (used.frame_stride > 1 || used.patience > 0)
      std::printf("schedule: training steps on %s; %d of %d epochs ran (patience %d, 0: off)\n",
                  used.frame_stride > 1 ? ("one frame in " + std::to_string(used.frame_stride)).c_str() : "every frame",
                  h.epochs_run, used.epochs, used.patience);
    report::Series tr{"training loss", {}, h.train_loss, {}}, va{"validation loss", {}, h.val_loss, {}};
    for (std::size_t i = 0; i < h.train_loss.size(); ++i) {
      tr.x.push_back(static_cast<double>(i + 1));
      va.x.push_back(static_cast<double>(i + 1));
    }
    fs::path png = t->out;
    png += ".loss.png";
    report::line_plot(png, {"rapl train rapl", "epoch", "Bradley-Terry loss"}, {tr, va});
    std::printf("wrote %s\n", png.c_str());
  });

  struct RewardArgs {
    fs::path model, demos, video, backbone;
    bool json = false;
    bool recentre = false;
  };
  auto r = std::make_shared<RewardArgs>();
  CLI::App* reward = app.add_subcommand("reward", "per-frame OT reward of a video against the closest demo");
  reward->add_option("--model", r->model, "model file")->required();
  reward->add_option("--demos", r->demos, "dataset of expert demonstrations")->required();
  reward->add_option("--video", r->video, "video file")->required();
  reward->add_option("--backbone", r->backbone, "backbone file (default: the one the model names)");
  reward->add_flag("--json", r->json, "print JSON");
  reward->add_flag("--recentre", r->recentre, kRecentreHelp);
  reward->callback([r] {
    const learn::RaplModel loaded = learn::load_model(r->model);
    auto backbone = graph::load_backbone_any(r->backbone.empty() ? fs::path(loaded.backbone_file) : r->backbone);
    const auto demos = learn::model_features(loaded, r->demos, *backbone);
    const std::vector<torch::Tensor> demo_features = demos.tensors();
    const learn::RaplModel model = r->recentre ? learn::recentred_on(loaded, demo_features) : loaded;
    const auto frames = data::read_video(r->video, demos.manifest.width, demos.manifest.height);
    int demo = -1;
    const torch::Tensor rew = learn::ot_reward(model, learn::extract_features(*backbone, frames, 64, model.last_stage != nullptr), demo_features, &demo);
    const std::string& demo_id = demos.episodes[static_cast<std::size_t>(demo)].id;
    if (r->json) {
      std::printf("{\"video\":\"%s\",\"demo\":\"%s\",\"reward\":[", r->video.c_str(), demo_id.c_str());
      for (long i = 0; i < rew.size(0); ++i) std::printf("%s%.6f", i ? "," : "", rew[i].item<double>());
      std::printf("]}\n");
    } else {
      std::printf("# %s against demo %s (%s)\n# frame reward\n", r->video.c_str(), demo_id.c_str(), model.method.c_str());
      for (long i = 0; i < rew.size(0); ++i) std::printf("%ld %.6f\n", i, rew[i].item<double>());
    }
  });

  auto e = std::make_shared<learn::ExperimentOptions>();
  auto report_dir = std::make_shared<fs::path>();
  auto equiet = std::make_shared<bool>(false);
  auto ethreads = std::make_shared<int>(1);
  auto eval_val = std::make_shared<double>(e->rapl.validation_fraction);
  CLI::App* eval = app.add_subcommand(
      "eval", "train RAPL and RLHF over a triplet-count sweep and score every method on held-out videos");
  eval->add_option("--data", e->data, "training dataset (the preferences refer to it)")->required();
  eval->add_option("--demos", e->demos, "expert demonstrations for the OT reward")->required();
  eval->add_option("--prefs", e->prefs, "preference JSONL (training episodes only)")->required();
  e->backbone = kShippedBackbone;
  eval->add_option("--backbone", e->backbone, kBackboneHelp);
  eval->add_option("--eval-data", e->eval_data, "score on this dataset's held-out videos (cross-embodiment)");
  eval->add_option("--eval-demos", e->eval_demos, "demos of the evaluation embodiment");
  eval->add_option("--triplets", e->triplet_counts, "triplet counts of the sweep")
      ->delimiter(',')->check(CLI::Range(1, 1000000))->capture_default_str();
  eval->add_option("--seeds", e->seeds, "seeds per count")->check(CLI::Range(1, 10000))->capture_default_str();
  eval->add_option("--seed", e->seed, "base seed")->capture_default_str();
  eval->add_option("--epsilon", e->rapl.epsilon, "Sinkhorn epsilon of RAPL and the OT baselines")->capture_default_str();
  eval->add_option("--loss-epsilon", e->rapl.loss_epsilon, "epsilon of RAPL's training loss (0: --epsilon)")->capture_default_str();
  eval->add_option("--dim", e->rapl.embedding_dim, "RAPL embedding dimension")->capture_default_str();
  eval->add_option("--epochs", e->rapl.epochs, "RAPL epochs")->capture_default_str();
  eval->add_option("--val", *eval_val,
                   "fraction of each seed's triplet subset held back for validation (best-epoch selection) by RAPL, the "
                   "variant and RLHF, in [0, 1); at least one is held back")
      ->capture_default_str();
  eval->add_option("--rlhf-epochs", e->rlhf.epochs, "RLHF epochs")->capture_default_str();
  eval->add_option("--lr", e->rapl.learning_rate, "RAPL Adam learning rate")->capture_default_str();
  eval->add_option("--anchor", e->rapl.anchor_weight, "RAPL L2 pull of the head towards its PCA start")->capture_default_str();
  eval->add_option("--frame-weight", e->rapl.frame_weight, "RAPL frame term weight (rapl train rapl --frame-weight)")
      ->capture_default_str();
  eval->add_option("--far-anchor-weight", e->rapl.far_anchor_weight,
                   "RAPL far-anchor term weight (rapl train rapl --far-anchor-weight)")
      ->capture_default_str();
  eval->add_option("--time-weight", e->rapl.time_weight, "RAPL time-contrastive term weight (rapl train rapl --time-weight)")
      ->capture_default_str();
  eval->add_option("--time-window", e->rapl.time_window, "RAPL time-contrastive window (rapl train rapl --time-window)")
      ->capture_default_str();
  eval->add_option("--demo-weight", e->rapl.demo_weight, "RAPL demo-anchored term weight (rapl train rapl --demo-weight)")
      ->capture_default_str();
  eval->add_flag("--demo-distance", e->rapl.demo_on_distance,
                 "RAPL demo-anchored term on the distance (rapl train rapl --demo-distance)");
  eval->add_flag("--last-stage", e->last_stage,
                 "also train and score rapl-last-stage (RAPL with the backbone's last stage trained too)");
  eval->add_option("--frame-stride", e->rapl.frame_stride, std::string("RAPL: ") + kFrameStrideHelp)
      ->check(CLI::Range(0, 1000))->capture_default_str();
  eval->add_option("--patience", e->rapl.patience, std::string("RAPL: ") + kPatienceHelp)
      ->check(CLI::Range(-1, 100000))->capture_default_str();
  eval->add_option("--last-stage-lr", e->rapl.last_stage_learning_rate, "Adam learning rate of rapl-last-stage's last stage")
      ->capture_default_str();
  eval->add_flag("--recentre", e->recentre,
                 "with --eval-demos: re-centre the OT methods (RAPL, rapl-last-stage, pretrained-OT) on the "
                 "evaluation embodiment's demos (rapl reward --recentre)");
  eval->add_option("--out", *report_dir, "report folder to write (must not exist)")->required();
  eval->add_option("--threads", *ethreads, kThreadsHelp)->check(CLI::Range(1, 256))->capture_default_str();
  eval->add_flag("-q,--quiet", *equiet, "no progress lines");
  eval->callback([e, report_dir, equiet, ethreads, eval_val] {
    e->progress = !*equiet;
    e->rapl.validation_fraction = e->rlhf.validation_fraction = *eval_val;
    torch::set_num_threads(*ethreads);
    const auto result = learn::run_experiment(*e);
    learn::write_experiment_report(result, *e, *report_dir);
    for (const auto& row : result.rows) {
      std::printf("%-28s %4s triplets  rho %.3f +- %.3f  tau %.3f  triplet acc %.3f", row.method.c_str(),
                  row.triplets ? std::to_string(row.triplets).c_str() : "-", row.rho_mean, row.rho_std,
                  row.tau_mean, row.accuracy_mean);
      if (std::isfinite(row.validation_loss))
        std::printf("  val loss %.4f acc %.3f return acc %.3f", row.validation_loss, row.validation_accuracy,
                    row.validation_return_accuracy);
      std::printf("\n");
    }
    std::printf("wrote %s/report.md\n", report_dir->c_str());
  });

  auto runs = std::make_shared<std::vector<fs::path>>();
  auto runs_out = std::make_shared<fs::path>();
  CLI::App* report = app.add_subcommand(
      "report", "one report of several rapl eval runs: a summary table and figure of every method's rho per run, "
                "then each run's table and data-efficiency curve (reads their report.json; re-runs nothing)");
  report->add_option("runs", *runs, "rapl eval --out folders, or their report.json")->required();
  report->add_option("--out", *runs_out, "report folder to write (must not exist)")->required();
  report->callback([runs, runs_out] {
    std::vector<learn::RunReport> read;
    for (const auto& run : *runs) read.push_back(learn::read_run_report(run));
    read = learn::named_runs(std::move(read));
    learn::write_runs_report(read, *runs_out);
    for (const auto& run : read) {
      std::printf("%-24s", run.name.c_str());
      const auto largest = learn::largest_rows(run);
      for (const char* m : {"rapl", "rapl-last-stage", "rlhf", "pretrained-ot"})
        if (largest.count(m)) std::printf("  %s %.3f", m, largest.at(m)->rho_mean);
      std::printf("\n");
    }
    std::printf("wrote %s/report.md\n", runs_out->c_str());
  });
}

}  // namespace rapl::cli
