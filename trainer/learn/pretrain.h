#pragma once
/// @file
/// `rapl pretrain`: self-supervised pre-training of a backbone on unlabeled frames, using no
/// preference, reward, state or behaviour label. Objective: time-contrastive InfoNCE
/// (TCN/SimCLR style): two frames of the same video at most `max_offset` steps apart, each
/// augmented (random shift, brightness/contrast jitter, pixel noise; optionally colour gains and
/// grey, see Augmentation), are a positive pair; every
/// other frame of the batch is a negative. A small projection head is trained with the backbone
/// and discarded. Held-out episodes are never used.
///
/// Options beyond the original recipe (the defaults keep it bit for bit): `same_video` > 1 draws
/// the anchors of a batch in groups of that many from one video, at least 2 * max_offset + 1
/// frames apart, so every anchor also has hard negatives from its own video (frames at a larger
/// time distance: the features must encode what changes within an episode, not only which
/// episode it is); `cosine` decays the learning rate to 0 over the steps; `dataset_weights`
/// (one per dataset) draws a dataset by weight and then one of its videos, so a large dataset
/// added to the mix does not take the others' share of the steps; `order_weight` > 0 adds the
/// temporal-order term (`temporal_order_loss`, below) on the anchors of each such group, or, with
/// `order_frames` > 0, on a set of frames of its own that InfoNCE never sees.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "shared/random/rng.h"

namespace rapl::learn {

/// What each image of a positive pair goes through (see augment(), below).
struct Augmentation {
  int shift_pixels = 8;  ///< random translation
  /// Colour terms, beyond the original recipe (0: off, its draws unchanged): each image's
  /// channels scaled by gains drawn uniformly in [1 - colour_gain, 1 + colour_gain], and each
  /// image turned to grey (luma 0.299 R + 0.587 G + 0.114 B in all three channels) with
  /// probability `grayscale`. They ask the features to hold without the hue of what is in view
  /// (an arm painted another colour is the same arm).
  double colour_gain = 0;
  double grayscale = 0;
};

struct PretrainOptions {
  std::vector<std::filesystem::path> datasets;
  std::string topology = "small-resnet";
  int steps = 3000;
  int batch = 64;            ///< positive pairs per step (2 x batch images)
  double learning_rate = 1e-3;
  double temperature = 0.1;
  int max_offset = 3;        ///< frames apart a positive pair may be
  Augmentation augmentation;
  int same_video = 1;        ///< anchors drawn per video (1: every pair from a fresh draw)
  /// How many of the batch's anchors are drawn in those groups; the rest come one per video.
  /// 0: all of them (the original behaviour of same_video).
  int grouped_anchors = 0;
  bool cosine = false;       ///< cosine learning-rate decay to 0 (false: constant)
  /// Empty: every training video equally likely (the original recipe). Else one weight >= 0 per
  /// dataset: a pair's video is drawn from dataset d with probability w_d / sum(w).
  std::vector<double> dataset_weights;
  /// Weight of the temporal-order term (0: off, the original recipe). Needs same_video >= 3, or
  /// order_frames > 0.
  double order_weight = 0;
  /// Frames per step drawn for the order term alone, in groups of `order_group` per video (0: the
  /// term reads the InfoNCE anchors' groups). They pass through the backbone with the InfoNCE
  /// images (one forward, so batch normalisation sees them all) but InfoNCE does not read them,
  /// and they are drawn and augmented from generators of their own: InfoNCE's pairs and
  /// augmentations are those of the run without them.
  int order_frames = 0;
  int order_group = 4;
  double order_temperature = 0.1;
  /// The order term reads the projection InfoNCE reads (64-d) instead of the backbone's features,
  /// so that the backbone need not put the videos' time order first in its own geometry.
  bool order_on_projection = false;
  /// InfoNCE leaves the other frames of an anchor's own video out of its negatives (with
  /// same_video > 1 they are otherwise hard negatives; the order term can then rank them instead).
  bool mask_same_video = false;
  std::uint64_t seed = 0;
  int threads = 2;           ///< intra-op threads (results are deterministic per thread count)
  std::filesystem::path out;
  bool progress = true;
};

struct PretrainResult {
  std::vector<double> loss;  ///< per step
  /// Per step the temporal-order term before its weight, when the term is on (else empty); NaN
  /// at a step where no group had three frames at distinct time distances.
  std::vector<double> order_loss;
  std::size_t frames = 0;    ///< unlabeled frames available
};

/// One positive pair: frames `anchor` and `positive` of video `video`.
struct PairIndex {
  std::size_t video = 0;
  long anchor = 0, positive = 0;
};

/// The `batch` pairs of one step over videos of the given lengths (each > max_offset), drawn
/// from `rng` in groups of `same_video` anchors per video (see PretrainOptions); with
/// `grouped_anchors` > 0 only the first that many are grouped and the rest drawn one per video.
/// A group's video is drawn uniformly, or, given `video_weights` (one >= 0 per video, not all 0),
/// with probability proportional to its weight. With same_video = 1 and no weights the draws are
/// those of the original recipe.
std::vector<PairIndex> sample_pairs(const std::vector<long>& lengths, int batch, int max_offset,
                                    int same_video, Rng& rng, const std::vector<double>& video_weights = {},
                                    int grouped_anchors = 0);

/// One step's draws: the InfoNCE pairs (`batch` of them, from `rng`, as sample_pairs draws them)
/// and, with `order_frames` > 0, the order term's own frames (`order_frames` anchors in groups of
/// `order_group`, from `order_rng` alone, so the pairs are those of the run without them; their
/// positives are drawn but not used). Without order frames `ordered` is empty.
struct StepDraws {
  std::vector<PairIndex> pairs, ordered;
};
StepDraws draw_step(const std::vector<long>& lengths, const PretrainOptions& options, Rng& rng, Rng& order_rng,
                    const std::vector<double>& video_weights = {});

/// @throws std::invalid_argument unless there is one weight per dataset, each finite and >= 0,
/// not all 0.
void check_dataset_weights(const std::vector<double>& dataset_weights, std::size_t datasets);

/// Per-video sampling weights for `dataset_weights`: each of dataset d's `videos[d]` videos gets
/// w_d / videos[d]. @throws std::invalid_argument when the counts differ, a weight is negative
/// or not finite, all are 0, or a weighted dataset has no usable video.
std::vector<double> video_weights_for(const std::vector<double>& dataset_weights,
                                      const std::vector<std::size_t>& videos);

/// The temporal-order term: within each group of anchors drawn from one video, an anchor's
/// features are more similar to the group's anchors nearer to it in time than to those farther.
/// `features` (one row per pair, the anchors' backbone features) are standardised over the rows
/// (mean and standard deviation per feature), and for every anchor i and two others j, k of its
/// video with |t_j - t_i| < |t_k - t_i| the term is softplus((cos(i, k) - cos(i, j)) / temperature),
/// averaged over all such (i, j, k). Unlabeled: only the frames' times within their videos are
/// read. An undefined tensor when no group has three anchors at distinct distances.
torch::Tensor temporal_order_loss(const torch::Tensor& features, const std::vector<PairIndex>& pairs,
                                  double temperature);

/// The augmentation of one image batch (N x 3 x H x W in [0, 1]), in this order: a random shift
/// of up to `shift_pixels` (pad by replication, crop back), brightness (-+0.15) and contrast
/// (x 0.75-1.25) jitter, pixel noise (sigma 0.02), then the colour terms when on; clamped to [0, 1].
torch::Tensor augment(const torch::Tensor& images, const Augmentation& augmentation, torch::Generator& gen);

/// Learning rate at `step` of `steps`: `base`, or with `cosine` base * (1 + cos(pi step/steps)) / 2.
double learning_rate_at(double base, int step, int steps, bool cosine);

/// Trains and writes the backbone to options.out. @throws std::exception with a clear message.
PretrainResult pretrain(const PretrainOptions& options);

}  // namespace rapl::learn
