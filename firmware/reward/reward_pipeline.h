#pragma once
/// @file
/// The robot's per-frame reward: camera frame → preprocess (resize to the artifact's input size
/// with its method, reorder channels, pixel → int8 table) → int8 encoder → streaming OT against
/// the expert demos' reference embeddings → published reward = reward.scale · ot_reward +
/// reward.offset, with the closest demo so far. docs/runtime.md.
///
/// Phases (ARCHITECTURE.md §5, STYLE.md lesson 4): init() validates the artifact and allocates
/// everything once (encoder arena, resize tables and buffers, dequantized references, the
/// streaming OT buffers for ot.max_frames frames, the episode's embeddings); push_frame(),
/// reset() and episode_rewards() allocate nothing, never throw, and report bad frames with a
/// FrameStatus. A refused frame gets no reward and leaves the episode unchanged (frame count,
/// OT state, closest demo, stored embeddings); only rejected_frames() moves.
///
/// End of episode: episode_rewards() are the rewards of all frames against the closest demo under
/// the final plan; they equal ot::solve_against_closest_reference on the same embeddings within
/// the stated tolerance (docs/runtime.md; tests/firmware/reward/reward_pipeline_test.cc).
///
/// Usage:
///   rapl::reward::RewardPipeline p;
///   std::string err;
///   if (!p.init(artifact, {}, &err)) { log(err); return; }      // init phase
///   p.reset();                                                   // episode start
///   rapl::reward::FrameReward r = p.push_frame(frame_view);      // per camera frame
///   if (r.status == rapl::reward::FrameStatus::kOk) publish(r.reward, r.closest_demo);
///   else log(rapl::reward::describe(r.status));
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "firmware/frames/frame_view.h"
#include "firmware/nn/encoder.h"
#include "firmware/reward/frame_status.h"
#include "firmware/reward/image_resizer.h"
#include "shared/artifact/artifact.h"
#include "shared/ot/sinkhorn_params.h"
#include "shared/ot/streaming_ot_reward.h"

namespace rapl::reward {

/// Scalar of the robot's OT (float: see docs/runtime.md for the streaming-vs-offline tolerance).
using OtScalar = float;

/// Wall time of each stage of one push_frame(), microseconds (steady clock).
struct StageLatency {
  double preprocess_us = 0;  ///< checks, resize, channel order, constant-frame check, pixel table
  double encode_us = 0;      ///< int8 encoder and dequantization of the embedding
  double ot_us = 0;          ///< streaming OT update against every demo
  double total_us = 0;       ///< the whole call
};

/// What push_frame() reports for one frame.
struct FrameReward {
  FrameStatus status = FrameStatus::kNotInitialized;
  /// 0-based index of the frame in the episode's OT sequence; -1 if the frame was refused.
  int frame_index = -1;
  /// Published reward: reward.scale * ot_reward + reward.offset (0 if refused).
  double reward = 0;
  /// OT reward of the newest frame against the closest demo, -t * sum_j C_tj P_tj, in [-2, 0].
  OtScalar ot_reward = 0;
  /// Total OT cost <C, P> against the closest demo (cost units, [0, 2]).
  OtScalar total_cost = 0;
  /// Index of the closest demo so far (smallest total cost), -1 if refused.
  int closest_demo = -1;
  /// Sinkhorn iterations this frame (largest over the demos) and whether all converged.
  int iterations = 0;
  bool converged = false;
  StageLatency latency;
};

struct PipelineOptions {
  /// Encoder ISA; empty: nn::best_isa() (which honours RAPL_NN_ISA).
  std::optional<nn::Isa> isa;
  /// Largest frame accepted (the resize tables are sized for it at init), pixels.
  int max_frame_width = 4096;
  int max_frame_height = 4096;
  /// A frame whose pixel range (max - min over every channel, after resizing) is below this is
  /// refused as kConstantFrame. 1 refuses exactly constant frames (all black, blank); raise it to
  /// also refuse near-constant noisy ones; 0 disables the check.
  int min_pixel_range = 1;
  /// The streaming OT runs in float; a stopping tolerance below this (the artifact may carry a
  /// double-precision 1e-9) is raised to it, since float cannot reach it (docs/ot.md).
  double min_float_tolerance = 1e-6;
};

class RewardPipeline {
 public:
  RewardPipeline() = default;
  RewardPipeline(const RewardPipeline&) = delete;
  RewardPipeline& operator=(const RewardPipeline&) = delete;

  /// Init phase (allocates). Checks that the input spec matches the encoder's input tensor, that
  /// the reference dimension equals the encoder's output size, that the OT cost is cosine, and
  /// that every reference frame is a usable (finite, non-zero) embedding.
  /// @return false with *error set; the pipeline is then uninitialised.
  bool init(const artifact::Artifact& artifact, const PipelineOptions& options, std::string* error);

  bool initialized() const { return initialized_; }

  /// Starts a new episode: forgets the frames, the OT warm start and the closest demo. No allocation.
  void reset();

  /// Run phase: one frame (any size up to the maximum; 8-bit; the input spec's channel count;
  /// PixelOrder says how its channels are ordered). No allocation, no exception.
  FrameReward push_frame(const frames::FrameView& frame);

  /// Frames accepted in this episode.
  int frame_count() const { return stream_.frame_count(); }
  /// Frames refused since init (all episodes).
  std::int64_t rejected_frames() const { return rejected_; }
  /// Capacity of an episode (the artifact's ot.max_frames).
  int max_frames() const { return stream_.max_frames(); }
  int demo_count() const { return stream_.reference_count(); }
  int embedding_dim() const { return dim_; }
  /// Closest demo after the last accepted frame, -1 before the first.
  int closest_demo() const { return stream_.closest_reference(); }
  /// Total OT cost against demo k after the last accepted frame.
  OtScalar total_cost(int k) const { return stream_.total_cost(k); }

  /// Published rewards (scale * ot + offset) of every frame of the episode against the closest
  /// demo under the current (final, at episode end) plan, into out[0, frame_count()). No allocation.
  /// @return kOk; kNotInitialized; kCapacityExceeded if out is smaller than frame_count().
  FrameStatus episode_rewards(std::span<double> out) const;
  /// The same as raw OT rewards in [-2, 0].
  FrameStatus episode_ot_rewards(std::span<OtScalar> out) const;

  /// Embedding of accepted frame t of this episode (embedding_dim() values). @pre 0 <= t < frame_count().
  std::span<const float> embedding(int t) const;
  /// The last preprocessed frame (input spec size, spec channel order), for diagnostics.
  std::span<const std::uint8_t> preprocessed() const { return resized_; }
  /// Dequantized reference embeddings, one matrix (frames x dim) per demo.
  std::span<const ot::Matrix<OtScalar>> references() const { return references_; }
  /// The OT parameters in use (the artifact's, tolerance raised to min_float_tolerance).
  const ot::SinkhornParams& ot_params() const { return params_; }
  const artifact::InputSpecRecord& input_spec() const { return spec_; }
  const artifact::RewardScaleRecord& reward_scale() const { return scale_; }
  const nn::Int8Encoder& encoder() const { return encoder_; }
  /// Bytes allocated at init: encoder arena, resize buffers, references, OT buffers (estimate
  /// of the OT part: its matrices), stored embeddings.
  std::size_t allocated_bytes() const { return allocated_bytes_; }

 private:
  FrameReward refuse(FrameReward r, FrameStatus status);

  bool initialized_ = false;
  PipelineOptions options_;
  artifact::InputSpecRecord spec_{};
  artifact::RewardScaleRecord scale_{1.0, 0.0};
  ot::SinkhornParams params_;
  nn::Int8Encoder encoder_;
  ImageResizer resizer_;
  std::vector<std::uint8_t> resized_;      // spec height x width x channels
  std::vector<float> embedding_;           // dim (the newest frame's)
  std::vector<float> episode_embeddings_;  // max_frames x dim, row-major
  mutable std::vector<OtScalar> reward_scratch_;  // max_frames, for episode_rewards()
  std::vector<ot::Matrix<OtScalar>> references_;
  ot::StreamingOtReward<OtScalar> stream_;
  std::int32_t output_zero_point_ = 0;
  int dim_ = 0;
  std::int64_t rejected_ = 0;
  std::size_t allocated_bytes_ = 0;
};

}  // namespace rapl::reward
