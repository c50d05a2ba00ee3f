#pragma once
/// @file
/// `rapl eval`: trains RAPL and RLHF on subsets of the user's triplets (a data-efficiency sweep
/// over triplet counts and seeds), and scores them on held-out videos beside the baselines that
/// need no preferences (pretrained-OT, TCC on the unlabeled demos, GT) and the two ceilings (OT with an oracle embedding, a
/// labelled linear probe). Training uses only the training split of the training dataset; the
/// scores use only held-out episodes of the evaluation dataset (by default the same dataset;
/// another embodiment's dataset and demos for the cross-embodiment run).
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "trainer/learn/evaluate.h"
#include "trainer/learn/rapl_model.h"
#include "trainer/learn/rlhf.h"
#include "trainer/learn/tcc.h"

namespace rapl::learn {

struct ExperimentOptions {
  std::filesystem::path data, demos, prefs, backbone;
  std::filesystem::path eval_data, eval_demos;  ///< empty: the training dataset and demos
  std::vector<int> triplet_counts = {25, 50, 100, 150};
  int seeds = 3;
  std::uint64_t seed = 0;
  int heldout_triplets = 300;
  RaplTrainOptions rapl;
  /// Also train and score the last-stage variant ("rapl-last-stage": the backbone's last stage
  /// trained with the head, on cached last-stage input maps) beside RAPL, same triplets and seeds.
  bool last_stage = false;
  /// When the reward's demos are not the training demos (eval_demos given): re-centre RAPL's,
  /// the last-stage variant's and pretrained-OT's standardisation on them (recentred_on). Off by
  /// default: it lifts the 2D cross-embodiment rows and sinks Kuka Group (docs/reward-learning.md).
  /// RLHF's per-frame rho cannot see a shift of its features' mean (its reward moves by a constant).
  bool recentre = false;
  RlhfTrainOptions rlhf;
  TccTrainOptions tcc;
  bool progress = true;
};

struct ExperimentRow {
  std::string method;
  int triplets = 0;  ///< 0 for methods that use no preferences
  std::vector<MethodScore> per_seed;
  double rho_mean = 0, rho_std = 0;  ///< over seeds (of the per-seed means over videos)
  double tau_mean = 0, accuracy_mean = 0;
  /// Per manifest category of the held-out videos: the mean over seeds of the per-seed mean rho
  /// (MethodScore::rho_by_category); a category is present when every seed has it.
  std::map<std::string, double> rho_by_category;
  /// RAPL's rows (rapl, rapl-last-stage): the mean over seeds of the kept epoch's validation
  /// figures, on the triplets each seed held back from its training subset (what `rapl train
  /// rapl` prints; what a user without GT can tune on): the loss, the triplet accuracy (closer
  /// video nearer the anchor in OT distance than the farther) and the return accuracy (closer
  /// video's OT reward return against the closest demo above the farther's, the measure of the
  /// held-out triplet accuracy). NaN for the other methods.
  double validation_loss = std::numeric_limits<double>::quiet_NaN();
  double validation_accuracy = std::numeric_limits<double>::quiet_NaN();
  double validation_return_accuracy = std::numeric_limits<double>::quiet_NaN();
};

/// A method's per-frame reward of one report video, in the method's own units (the figure
/// min-max normalises it).
struct RewardCurve {
  std::string method;
  int triplets = 0;            ///< 0 for methods that use no preferences
  std::vector<double> reward;  ///< per frame
};

/// The entropic OT plan between a report video and an expert demo under one representation
/// (the paper's coupling figure).
struct CouplingPlan {
  std::string representation;  ///< pretrained-ot | rapl | ceiling:oracle-embedding-ot
  int triplets = 0;            ///< 0 for representations that use no preferences
  std::string demo;            ///< id of the expert demo (eval demos)
  double total_cost = 0;       ///< <C, P>, the OT distance
  std::vector<std::vector<double>> plan;  ///< [video frame][demo frame]; sums to 1
};

/// One held-out video shown in the figures.
struct ReportVideo {
  std::string role;            ///< "preferred" | "disliked"
  std::string id, category;    ///< category from the manifest
  bool by_category = true;     ///< false: no held-out video has that category; chosen by GT return
  double gt_return = 0;        ///< sum of the GT per-frame rewards
  std::vector<RewardCurve> curves;  ///< "gt" first
  std::vector<CouplingPlan> plans;  ///< one per representation
};

struct ExperimentResult {
  std::vector<ExperimentRow> rows;
  int heldout_videos = 0;
  std::string train_set, eval_set;
  std::string eval_demos;  ///< the reward's demos, when not the training demos (then
                           ///< ExperimentOptions::recentre says whether they were re-centred on)
  /// The figures' videos: the held-out preferred video with the highest GT return, then the
  /// disliked one with the lowest (by GT return alone when the category is missing). Methods
  /// trained on triplets enter with the largest triplet count, first seed. Each plan is taken
  /// against the demo closest to the *preferred* video under that representation (smallest
  /// total OT cost), so both videos of a representation face the same demo. Empty: no figures.
  std::vector<ReportVideo> videos;
};

ExperimentResult run_experiment(const ExperimentOptions& options);

/// The figures' videos among `heldout` (ids of `manifest`, GT rewards in `gt`): the "preferred"
/// one with the highest GT return, then the "disliked" one with the lowest; when no held-out
/// video has the category, the highest (lowest) GT return of all. Ties: the first in `heldout`.
/// Each comes with its "gt" curve. @pre every id is in both. @throws std::invalid_argument when
/// heldout is empty.
std::vector<ReportVideo> pick_report_videos(const data::Manifest& manifest, const std::vector<std::string>& heldout,
                                            const std::map<std::string, std::vector<double>>& gt);

/// Writes report.json, report.md and plots into a new folder (atomically): data-efficiency.png,
/// rho-bars.png and, when result.videos is set, reward-preferred.png, reward-disliked.png and
/// coupling.png (rows: the videos, columns: the representations).
/// @throws std::runtime_error when the folder exists (nothing is written) or gnuplot fails.
void write_experiment_report(const ExperimentResult& result, const ExperimentOptions& options,
                             const std::filesystem::path& out_dir);

}  // namespace rapl::learn
