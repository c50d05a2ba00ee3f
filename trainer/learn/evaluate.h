#pragma once
/// @file
/// How well a learned reward follows the user's (ground-truth) reward, on held-out videos only,
/// with the paper's measures:
///  - Spearman's rho between a method's per-frame reward and the GT per-frame reward, per video,
///    averaged over videos (videos whose GT reward is constant have no rank correlation and are
///    counted as skipped);
///  - Kendall's tau-b between the methods' episode returns and the GT returns;
///  - held-out triplet accuracy: the fraction of held-out ranked triplets whose closer video the
///    method prefers to the farther one (by return).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "trainer/learn/features.h"
#include "trainer/learn/ot_torch.h"
#include "trainer/prefs/preferences.h"

namespace rapl::learn {

/// A method's per-frame reward of an episode, from the episode's id and backbone features.
using RewardFn = std::function<std::vector<double>(const std::string& id, const torch::Tensor& features)>;

struct MethodScore {
  std::string method;
  double rho_mean = 0, rho_std = 0;  ///< over videos
  int videos = 0, skipped = 0;
  double kendall_tau = 0;            ///< episode returns vs GT returns
  double triplet_accuracy = 0;
  /// Mean per-video rho over the videos of each manifest category (preferred, disliked,
  /// partial, failure, unknown) that have one; a category none of whose videos has a rho is
  /// absent. Says where a reward fails, e.g. on disliked videos only.
  std::map<std::string, double> rho_by_category;
  std::map<std::string, int> videos_by_category;  ///< videos with a rho, per category
};

/// GT per-frame rewards of the given episodes, from the dataset's .jsonl files.
std::map<std::string, std::vector<double>> read_gt_rewards(const std::filesystem::path& dataset,
                                                           const data::Manifest& manifest,
                                                           const std::vector<std::string>& ids);

/// Scores one method on the episodes `ids` (held out) of `features`.
MethodScore score_method(const std::string& name, const RewardFn& reward, const DatasetFeatures& features,
                         const std::vector<std::string>& ids,
                         const std::map<std::string, std::vector<double>>& gt,
                         const std::vector<prefs::Triplet>& heldout_triplets);

/// OT reward of an embedded video (T x D) against the closest of several embedded demos.
/// `demo_costs`, when given, receives the total OT cost against every demo, in demo order.
torch::Tensor ot_reward_embedded(const torch::Tensor& video, const std::vector<torch::Tensor>& demos,
                                 const TorchOtParams& ot, int* demo_index = nullptr,
                                 std::vector<double>* demo_costs = nullptr);

/// The "oracle embedding" of a frame: its GT reward r mapped to the unit circle,
/// (cos(pi u), sin(pi u)) with u = (r - lo) / (hi - lo), so the cosine cost is monotone in the
/// reward difference. The ceiling of what an OT reward can reach with a perfect embedding.
torch::Tensor oracle_embedding(const std::vector<double>& gt_rewards, double lo, double hi);

/// The labelled linear probe (a ceiling for linear heads on this backbone): ridge regression of
/// the per-frame GT reward on standardised backbone features, fitted on training episodes.
RewardFn fit_linear_probe(const DatasetFeatures& features, const std::vector<std::string>& train_ids,
                          const std::map<std::string, std::vector<double>>& gt, double ridge = 1.0);

}  // namespace rapl::learn
