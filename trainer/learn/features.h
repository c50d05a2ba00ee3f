#pragma once
/// @file
/// Backbone features of every frame of a dataset, cached on disk: the backbone is frozen during
/// RAPL training, so its features are computed once per (backbone weights, frame).
///
/// Cache file: DATASET/features/<topology>-<digest>.feat (digest = weights_digest, hex;
/// <topology>-<digest>-last-stage-input.feat for the last stage's input maps). It
/// stores, per episode, a 64-bit hash of every decoded frame and the float32 features. A frame
/// whose hash differs (the video changed) is recomputed; a file that does not parse is ignored
/// and rewritten. Written atomically.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trainer/data/dataset.h"
#include "trainer/learn/backbone.h"

namespace rapl::learn {

struct EpisodeFeatures {
  std::string id;
  torch::Tensor features;  ///< length x dim, float32
};

struct DatasetFeatures {
  data::Manifest manifest;
  std::string topology;
  std::uint64_t digest = 0;
  int dim = 0;
  /// True: each frame's row is the backbone's last-stage input maps, flattened (dim = C*H*W,
  /// map_shape = {C, H, W}), for RAPL's last-stage variant; false: the pooled features.
  bool last_stage_input = false;
  std::vector<long> map_shape;
  std::vector<EpisodeFeatures> episodes;  ///< in manifest order
  std::size_t computed_frames = 0;        ///< frames that went through the backbone this time
  const EpisodeFeatures& at(const std::string& id) const;
  /// Every episode's features, in manifest order (what train_rapl and ot_reward take as demos).
  std::vector<torch::Tensor> tensors() const;
};

/// 64-bit hash of a frame's pixels (and size).
std::uint64_t frame_hash(const cv::Mat& frame);

/// Loads the features from the cache, computing (and caching) whatever is missing or stale.
/// @throws data::DataError for unreadable videos; std::runtime_error naming episode and frame
/// when the backbone produces a non-finite feature.
DatasetFeatures dataset_features(const std::filesystem::path& dataset, Backbone& backbone,
                                 bool progress = true, bool last_stage_input = false);

}  // namespace rapl::learn
