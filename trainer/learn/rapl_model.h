#pragma once
/// @file
/// The RAPL embedding: standardisation of backbone features with training-set statistics, then
/// a linear head to `dim` (32 by default), trained so that OT distances between embedded videos
/// follow the user's triplet rankings (Bradley-Terry over OT distances, the paper's eq. for
/// P(closer > farther | anchor) = e^{-d(a,c)} / (e^{-d(a,c)} + e^{-d(a,f)})).
///
/// A model file records which backbone it belongs to (topology and weights digest): using it
/// with another backbone's features is refused.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trainer/learn/features.h"
#include "trainer/learn/ot_torch.h"
#include "trainer/prefs/preferences.h"

namespace rapl::learn {

struct RaplModel {
  std::string method = "rapl";          ///< rapl | pretrained-ot (identity head)
  std::string backbone_topology;
  std::uint64_t backbone_digest = 0;
  std::string backbone_file;            ///< where the backbone was loaded from (informative)
  torch::Tensor mean, inv_std;          ///< F: feature standardisation (training statistics)
  torch::Tensor weight, bias;           ///< dim x F, dim: the head
  TorchOtParams ot;
  /// The last-stage variant (method "rapl-last-stage"): the backbone's last stage, trained with
  /// the head (a copy_last_stage backbone, in eval mode). Then embed() takes the last stage's
  /// input maps, flattened (C*H*W per frame, map_shape = {C, H, W}), instead of pooled features.
  /// Null for the head-only model.
  std::shared_ptr<Backbone> last_stage;
  std::vector<long> map_shape;
  /// F: the mean feature (pooled(), before standardisation) of the expert demos the model was
  /// trained against, over all their frames; undefined for a model trained without demos.
  /// recentred_on() uses it to follow the reward's demos to another embodiment.
  torch::Tensor demo_mean;
  /// The frame size (pixels) of the videos the model was trained on; 0 x 0 in files written
  /// before it was recorded (then only a last-stage model's map shape is checked).
  int frame_width = 0, frame_height = 0;

  int feature_dim() const { return static_cast<int>(mean.size(0)); }
  int embedding_dim() const { return static_cast<int>(weight.size(0)); }
  /// The features the head sees: `features` itself, or the trained last stage's pooled output
  /// of last-stage input maps (... x C*H*W -> ... x F).
  torch::Tensor pooled(const torch::Tensor& features) const;
  /// Embeds backbone features (T x F, or B x T x F) -> T x dim (differentiable in weight/bias
  /// and the last stage's parameters).
  torch::Tensor embed(const torch::Tensor& features) const;
};

void save_model(const RaplModel& model, const std::filesystem::path& file);
/// @throws std::runtime_error naming the file.
RaplModel load_model(const std::filesystem::path& file);
/// @throws std::runtime_error when features come from another backbone than the model's, or
/// from videos of another frame size than the model was trained on.
void check_backbone(const RaplModel& model, const DatasetFeatures& features);
/// @throws std::runtime_error naming `dataset` when its videos' frame size differs from the
/// frame size of `reference`'s videos (`reference_name`: what to call that dataset). Checked on the
/// manifests, before any feature is computed.
void check_frame_size(const data::Manifest& manifest, const std::filesystem::path& dataset,
                      const data::Manifest& reference, const std::string& reference_name);
/// A dataset's features as the model takes them (pooled, or the last stage's input maps for
/// rapl-last-stage), checked with check_backbone (its errors name the dataset).
DatasetFeatures model_features(const RaplModel& model, const std::filesystem::path& dataset, Backbone& backbone,
                               bool progress = false);

struct RaplTrainOptions {
  int embedding_dim = 32;
  /// 1.0, the research code's gamma = 1/eps = 1: validation triplets cannot tell 0.1 to 3 apart
  /// (docs/reward-learning.md), while per-frame rewards need a plan that is not sharp.
  double epsilon = 1.0;
  /// The ε of the training loss's OT distances (0: `epsilon`). The model keeps `epsilon` for
  /// its reward.
  double loss_epsilon = 0.0;
  int ot_iterations = 100;
  double learning_rate = 1e-3;
  int batch = 10;              ///< triplets per step
  int epochs = 100;
  double validation_fraction = 0.2;
  double anchor_weight = 1e-2; ///< L2 pull of the head towards its PCA initialisation
  /// Weight of the demo-anchored term beside the paper's triplet loss (0: the paper's loss
  /// alone). Every triplet a > c > f implies the orderings a > c, a > f, c > f; with the expert
  /// demos as the user's preferred videos, the user ranks (demo, better, worse) the same way, so
  /// the term asks the OT reward against the closest demo to follow each implied pair. It is the
  /// Bradley-Terry loss on the reward's returns, as RLHF's is on its own:
  /// R(x) = sum_t r_t = -n_x min_e d(e, x) and softplus(R(worse) - R(better)). No labels beyond
  /// the triplets. 1 by default since 2026-12-20: validation triplets choose it over 0 on every
  /// dataset measured (docs/reward-learning.md); it needs the demos.
  double demo_weight = 1.0;
  /// The demo-anchored term on the distance, softplus(D(better) - D(worse)) with
  /// D(x) = min_e d(e, x): the form before 2026-12-19, n_x times flatter.
  bool demo_on_distance = false;
  /// Weight of the paper's term read from the ranking's other end (0: off): a triplet
  /// anchor > closer > farther also says the worst video is nearer the middle one than the best
  /// one, d(farther, closer) < d(farther, anchor), when the user's preference orders videos along
  /// one scale. The same Bradley-Terry form; no labels beyond the triplets. Off by default: it
  /// trades rows without lifting their mean, and validation does not choose it
  /// (docs/reward-learning.md, "The triplet read from its other end", 2026-12-23).
  double far_anchor_weight = 0.0;
  /// Weight of a term keeping each training video's frame-to-frame cost matrix at its PCA-start
  /// value (0: off): the triplets move videos apart, this keeps the frames within a video arranged
  /// as the backbone had them (docs/reward-learning.md has the measurements).
  double frame_weight = 0.0;
  /// Weight of a time-contrastive term on each training video's frames (0: off): a frame's
  /// neighbours within `time_window` steps are its positives, the rest of the same video its
  /// negatives (InfoNCE over cosine similarity / `time_temperature`). Unlabeled: it keeps the
  /// frames of a video ordered by time without tying the head to the backbone's geometry.
  double time_weight = 0.0;
  int time_window = 2;
  double time_temperature = 0.1;
  /// The last-stage variant's Adam step for the last stage's parameters (the head keeps
  /// learning_rate); anchor_weight pulls them towards their pre-trained values too.
  double last_stage_learning_rate = 1e-4;
  /// Training steps see every `frame_stride`-th frame of each video and demo, from an offset
  /// drawn per episode and step (1: every frame). The OT distances of a step then approximate
  /// the full videos' with a k-times shorter sequence, which cuts the last-stage variant's
  /// forward and backward passes k times and the OT k² times. Validation, the checkpoint choice
  /// and the model's reward use every frame; the frame term compares a step's frames with the
  /// start costs of the same frames. Refused above 1 with the time-contrastive term (its window
  /// counts frames). 0, the default: 1 for the head alone and with the time-contrastive term,
  /// kLastStageFrameStride for the last-stage variant (docs/reward-learning.md: validation
  /// loss equal on average, held-out ρ -0.021 to +0.011 per row, 3.4 times faster; with the
  /// frame term ρ as on every frame, 2026-12-22).
  int frame_stride = 0;
  /// Stop when the validation loss has not improved for this many epochs (0: run every epoch).
  /// The model is the best epoch's either way. -1, the default: 0 for the head alone,
  /// kLastStagePatience for the last-stage variant.
  int patience = -1;
  std::uint64_t seed = 0;
  bool progress = true;
};

/// The last-stage variant's defaults for frame_stride and patience.
inline constexpr int kLastStageFrameStride = 3;
inline constexpr int kLastStagePatience = 10;

/// `options` with frame_stride and patience resolved for the head alone (last_stage false) or
/// the last-stage variant: what train_rapl trains with. @throws std::invalid_argument for a
/// frame stride below 0, patience below -1, or a frame stride above 1 with the
/// time-contrastive term.
RaplTrainOptions resolved(const RaplTrainOptions& options, bool last_stage);

struct RaplTrainHistory {
  std::vector<double> train_loss, val_loss, val_accuracy;  ///< per epoch
  /// Per epoch when demos were given: the fraction of validation triplets whose closer video
  /// has the higher OT reward return against the closest demo (the ranking the reward makes).
  std::vector<double> val_return_accuracy;
  int best_epoch = -1;
  int epochs_run = 0;  ///< fewer than RaplTrainOptions::epochs when patience stopped it
  std::vector<prefs::Triplet> validation;  ///< the triplets held back for validation
  std::size_t train_triplets = 0, val_triplets = 0;
};

/// Trains the head on cached features, with `options` resolved() for the kind of features. `demos` (backbone features of the expert demos, of the
/// same kind as `features`) is needed when options.demo_weight > 0; given, the model records
/// their demo_mean. With last-stage input
/// features (features.last_stage_input), trains the last stage of `backbone` (the one the
/// features came from) with the head: the last-stage variant. @throws std::runtime_error when the
/// loss becomes non-finite (naming the epoch and step) or when triplets name unknown episodes;
/// std::invalid_argument when demo_weight > 0 without demos, or for last-stage input features
/// without their backbone.
RaplModel train_rapl(const DatasetFeatures& features, const std::vector<prefs::Triplet>& triplets,
                     const RaplTrainOptions& options, RaplTrainHistory* history,
                     const std::vector<torch::Tensor>& demos = {}, Backbone* backbone = nullptr);

/// The demo-anchored term of the loss (RaplTrainOptions::demo_weight) for these triplets: mean
/// over the three orderings each implies of softplus(R(worse) - R(better)), with
/// R(x) = -n_x D(x) the return of x's OT reward and D(x) the OT distance of x to its closest
/// demo; with `on_distance`, softplus(D(better) - D(worse)).
torch::Tensor demo_anchored_loss(const RaplModel& model, const DatasetFeatures& features,
                                 const std::vector<torch::Tensor>& demos,
                                 const std::vector<prefs::Triplet>& triplets, bool on_distance = false);

/// Fraction of `triplets` whose closer video has the higher OT reward return against the
/// closest of `demos` (R(closer) > R(farther), R(x) = sum_t r_t): the ranking the reward makes,
/// as `rapl eval`'s held-out triplet accuracy counts it. NaN for no triplets.
/// @throws std::invalid_argument without demos; std::runtime_error for unknown episodes.
double return_triplet_accuracy(const RaplModel& model, const DatasetFeatures& features,
                               const std::vector<torch::Tensor>& demos, const std::vector<prefs::Triplet>& triplets);

/// The time-contrastive term (RaplTrainOptions::time_weight) of one embedded video (T x dim):
/// mean over frames t of -log(sum_{0<|u-t|<=window} e^{s_tu} / sum_{u != t} e^{s_tu}), with
/// s_tu the cosine similarity of frames t and u over `temperature`. 0 for a video too short to
/// have a negative (T <= window + 1).
torch::Tensor time_contrastive_loss(const torch::Tensor& embedded, int window, double temperature);

/// Mean of pooled() over all frames of `demos` (features of the kind the model takes), F.
/// @throws std::invalid_argument for no demos.
torch::Tensor demo_feature_mean(const RaplModel& model, const std::vector<torch::Tensor>& demos);

/// The model re-centred on the demos its reward is taken against: the standardisation mean
/// moves by demo_feature_mean(demos) - model.demo_mean, so those demos sit where the training
/// demos sat. Features of another embodiment (another robot, another tool) are offset as a
/// whole from the training embodiment's; re-centring removes that offset before the head, and
/// the cosine cost no longer sees it. Unlabeled: it reads the demos only. The demos the model
/// was trained against give the model itself, bit for bit. The result records these demos'
/// mean as its demo_mean, so re-centring it again on them changes nothing.
/// @throws std::invalid_argument for a model without demo_mean (trained without demos) or no
/// demos.
RaplModel recentred_on(const RaplModel& model, const std::vector<torch::Tensor>& demos);

/// The untrained baseline: standardised backbone features, identity head. @throws
/// std::invalid_argument for last-stage input features.
RaplModel pretrained_ot_model(const DatasetFeatures& features, const TorchOtParams& ot);

/// @throws std::runtime_error naming the first episode and frame with a NaN or inf feature.
void check_finite(const DatasetFeatures& features);

/// Triplets to train or score on: each names three different episodes of `features`, and every
/// feature is finite. @throws std::runtime_error naming the triplet (counted from 1) and the
/// episode, or check_finite's message.
void check_triplets(const DatasetFeatures& features, const std::vector<prefs::Triplet>& triplets);

/// @throws std::invalid_argument naming the value when a validation fraction is not finite or
/// outside [0, 1).
void check_validation_fraction(double fraction);

/// The triplets held back for validation and those trained on: the first
/// round(fraction * n) of `shuffled` (at least 1, and at most n - 1 so that one is trained on)
/// and the rest. @throws std::invalid_argument for fewer than 2 triplets, or as
/// check_validation_fraction.
struct ValidationSplit {
  std::vector<prefs::Triplet> validation, train;
};
ValidationSplit split_validation(const std::vector<prefs::Triplet>& shuffled, double fraction);

/// The paper's Bradley-Terry term of the training loss, the mean over `triplets` of
/// -log(e^-d_c / (e^-d_c + e^-d_f)) with d the OT distances to the anchor (differentiable).
torch::Tensor preference_loss(const RaplModel& model, const DatasetFeatures& features,
                              const std::vector<prefs::Triplet>& triplets);

/// The triplets read from their other end, as the far-anchor term reads them: each with its
/// farther video as the anchor and its anchor as the farther one (the closer one stays).
std::vector<prefs::Triplet> read_from_farther(const std::vector<prefs::Triplet>& triplets);

/// Fraction of triplets whose closer video is nearer to the anchor than the farther one.
double triplet_accuracy(const RaplModel& model, const DatasetFeatures& features,
                        const std::vector<prefs::Triplet>& triplets);

/// Per-frame OT reward of a video (T x F backbone features) against the closest demo:
/// returns the reward (T) and sets *demo_index.
torch::Tensor ot_reward(const RaplModel& model, const torch::Tensor& video_features,
                        const std::vector<torch::Tensor>& demo_features, int* demo_index);

}  // namespace rapl::learn
