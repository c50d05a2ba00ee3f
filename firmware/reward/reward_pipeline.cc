#include "firmware/reward/reward_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "shared/ot/ot_status.h"

namespace rapl::reward {
namespace {

using Clock = std::chrono::steady_clock;

double us_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

std::string dims_text(std::uint32_t w, std::uint32_t h, std::uint32_t c) {
  return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c);
}

}  // namespace

bool RewardPipeline::init(const artifact::Artifact& a, const PipelineOptions& options, std::string* error) {
  initialized_ = false;
  options_ = options;
  if (std::string e = artifact::validate_input_spec(a.input); !e.empty()) {
    *error = "input spec: " + e;
    return false;
  }
  if (std::string e = artifact::validate_references(a.references); !e.empty()) {
    *error = "reference set: " + e;
    return false;
  }
  if (std::string e = artifact::validate_ot_params(a.ot); !e.empty()) {
    *error = "OT parameters: " + e;
    return false;
  }
  if (a.ot.cost != static_cast<std::uint32_t>(artifact::OtCost::kCosine)) {
    *error = "OT parameters: cost " + std::to_string(a.ot.cost) + " is not supported (only cosine)";
    return false;
  }
  if (!std::isfinite(a.reward.scale) || !std::isfinite(a.reward.offset)) {
    *error = "reward scale: scale and offset must be finite";
    return false;
  }
  if (options.max_frame_width < 1 || options.max_frame_height < 1 || options.min_pixel_range < 0 ||
      !(options.min_float_tolerance >= 0)) {
    *error = "pipeline options: max frame size must be >= 1, min_pixel_range and min_float_tolerance >= 0";
    return false;
  }

  const nn::Isa isa = options.isa ? *options.isa : nn::best_isa();
  if (encoder_.init(a.graph, isa, error) != nn::EncoderStatus::kOk) {
    *error = "encoder: " + *error;
    return false;
  }
  const artifact::TensorRecord& in = encoder_.input_tensor();
  if (encoder_.set_input_spec(a.input) != nn::EncoderStatus::kOk) {
    *error = "input spec " + dims_text(a.input.width_px, a.input.height_px, a.input.channels) +
             " (width x height x channels) does not match the encoder's input tensor " +
             dims_text(in.dims[2], in.dims[1], in.dims[3]);
    return false;
  }
  dim_ = static_cast<int>(encoder_.output_elements());
  output_zero_point_ = encoder_.output_tensor().zero_point;
  if (a.references.dim != static_cast<std::uint32_t>(dim_)) {
    *error = "reference set: dimension " + std::to_string(a.references.dim) + " differs from the encoder's output size " +
             std::to_string(dim_);
    return false;
  }

  // Dequantize the references: real = scale[frame] * q.
  references_.clear();
  std::size_t frame = 0;
  for (std::uint32_t len : a.references.lengths) {
    ot::Matrix<OtScalar> m(len, dim_);
    for (std::uint32_t i = 0; i < len; ++i, ++frame)
      for (int j = 0; j < dim_; ++j)
        m(i, j) = a.references.scales[frame] * static_cast<float>(a.references.values[frame * dim_ + j]);
    references_.push_back(std::move(m));
  }

  params_ = ot::SinkhornParams{};
  params_.epsilon = a.ot.epsilon;
  params_.max_iterations = static_cast<int>(a.ot.max_iterations);
  params_.tolerance = std::max(a.ot.tolerance, options.min_float_tolerance);
  params_.method = ot::SinkhornMethod::kStabilizedScaling;
  const int max_frames = static_cast<int>(a.ot.max_frames);
  if (ot::OtStatus s = stream_.init(references_, max_frames, params_); s != ot::OtStatus::kOk) {
    *error = std::string("streaming OT: ") + ot::ot_status_message(s) + " (a reference frame is zero, NaN or inf?)";
    return false;
  }

  spec_ = a.input;
  scale_ = a.reward;
  if (!resizer_.init(static_cast<int>(spec_.width_px), static_cast<int>(spec_.height_px),
                     static_cast<int>(spec_.channels), static_cast<artifact::ResizeMethod>(spec_.resize),
                     options.max_frame_width, options.max_frame_height, error))
    return false;
  resized_.assign(static_cast<std::size_t>(spec_.width_px) * spec_.height_px * spec_.channels, 0);
  embedding_.assign(dim_, 0.f);
  episode_embeddings_.assign(static_cast<std::size_t>(max_frames) * dim_, 0.f);
  reward_scratch_.assign(max_frames, 0.f);
  rejected_ = 0;

  std::size_t ref_frames = 0;
  for (const auto& m : references_) ref_frames += static_cast<std::size_t>(m.rows());
  const std::size_t resize_bytes =
      2 * static_cast<std::size_t>(std::max(options.max_frame_width, options.max_frame_height)) * 12 +
      resized_.size() * 9;  // area tables (12 bytes an entry) and row buffers, upper bound
  // StreamingOtReward keeps per reference a unit-row copy, cost and kernel (max_frames x m_k).
  const std::size_t ot_bytes = sizeof(OtScalar) * (ref_frames * (dim_ + 2 * static_cast<std::size_t>(max_frames)) +
                                                   references_.size() * 8 * static_cast<std::size_t>(max_frames));
  allocated_bytes_ = encoder_.arena_bytes() + resize_bytes + ref_frames * dim_ * sizeof(OtScalar) + ot_bytes +
                     (episode_embeddings_.size() + embedding_.size() + reward_scratch_.size()) * sizeof(float);
  initialized_ = true;
  return true;
}

void RewardPipeline::reset() {
  if (initialized_) stream_.reset();
}

FrameReward RewardPipeline::refuse(FrameReward r, FrameStatus status) {
  r.status = status;
  r.frame_index = -1;
  r.closest_demo = -1;
  ++rejected_;
  return r;
}

FrameReward RewardPipeline::push_frame(const frames::FrameView& frame) {
  const Clock::time_point t0 = Clock::now();
  FrameReward r;
  if (!initialized_) return r;
  auto finish_refused = [&](FrameStatus s, Clock::time_point stage_start, double* stage) {
    const Clock::time_point t = Clock::now();
    *stage = us_between(stage_start, t);
    r.latency.total_us = us_between(t0, t);
    return refuse(r, s);
  };

  // Preprocess: checks first (cheap), then resize, channel order, constant-frame check, int8 input.
  if (stream_.frame_count() >= stream_.max_frames())
    return finish_refused(FrameStatus::kCapacityExceeded, t0, &r.latency.preprocess_us);
  if (frame.data == nullptr || frame.width < 1 || frame.height < 1 || frame.channels < 1)
    return finish_refused(FrameStatus::kBadFrame, t0, &r.latency.preprocess_us);
  if (frame.element_bytes != 1) return finish_refused(FrameStatus::kBadPixelType, t0, &r.latency.preprocess_us);
  if (frame.channels != static_cast<int>(spec_.channels))
    return finish_refused(FrameStatus::kBadChannelCount, t0, &r.latency.preprocess_us);
  if (frame.stride_bytes < static_cast<std::size_t>(frame.width) * frame.channels)
    return finish_refused(FrameStatus::kBadFrame, t0, &r.latency.preprocess_us);
  if (frame.width > resizer_.max_src_width() || frame.height > resizer_.max_src_height())
    return finish_refused(FrameStatus::kFrameTooLarge, t0, &r.latency.preprocess_us);

  resizer_.resize(frame.data, frame.width, frame.height, frame.stride_bytes, resized_.data());
  const bool spec_bgr = spec_.channel_order == static_cast<std::uint32_t>(artifact::ChannelOrder::kBgr);
  const bool frame_bgr = frame.order == frames::PixelOrder::kBgr;
  const std::size_t cn = spec_.channels;
  if (cn >= 3 && spec_bgr != frame_bgr)
    for (std::size_t i = 0; i < resized_.size(); i += cn) std::swap(resized_[i], resized_[i + 2]);
  if (options_.min_pixel_range > 0) {
    std::uint8_t lo = 255, hi = 0;
    for (std::uint8_t v : resized_) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (static_cast<int>(hi) - static_cast<int>(lo) < options_.min_pixel_range)
      return finish_refused(FrameStatus::kConstantFrame, t0, &r.latency.preprocess_us);
  }
  encoder_.set_input_pixels(resized_);
  const Clock::time_point t1 = Clock::now();
  r.latency.preprocess_us = us_between(t0, t1);

  // Encode, then check the embedding before it reaches the OT.
  encoder_.run();
  const std::span<const std::int8_t> q = encoder_.output();
  bool all_zero = true, all_clipped = true;
  for (std::int8_t v : q) {
    all_zero = all_zero && v == output_zero_point_;
    all_clipped = all_clipped && (v == -128 || v == 127);
  }
  if (all_zero || all_clipped) return finish_refused(FrameStatus::kDegenerateEmbedding, t1, &r.latency.encode_us);
  encoder_.output_real(embedding_);
  for (float v : embedding_)
    if (!std::isfinite(v)) return finish_refused(FrameStatus::kNonFiniteEmbedding, t1, &r.latency.encode_us);
  const Clock::time_point t2 = Clock::now();
  r.latency.encode_us = us_between(t1, t2);

  // Streaming OT against every demo.
  ot::StreamingFrameReward<OtScalar> fr;
  const ot::OtStatus s = stream_.push_frame(embedding_, &fr);
  if (s != ot::OtStatus::kOk) {
    const FrameStatus fs = s == ot::OtStatus::kCapacityExceeded ? FrameStatus::kCapacityExceeded
                           : s == ot::OtStatus::kZeroVector      ? FrameStatus::kDegenerateEmbedding
                           : s == ot::OtStatus::kNonFiniteInput  ? FrameStatus::kNonFiniteEmbedding
                                                                 : FrameStatus::kOtFailure;
    return finish_refused(fs, t2, &r.latency.ot_us);
  }
  std::copy(embedding_.begin(), embedding_.end(),
            episode_embeddings_.begin() + static_cast<std::ptrdiff_t>(fr.frame_index) * dim_);
  const Clock::time_point t3 = Clock::now();
  r.latency.ot_us = us_between(t2, t3);
  r.latency.total_us = us_between(t0, t3);
  r.status = FrameStatus::kOk;
  r.frame_index = fr.frame_index;
  r.ot_reward = fr.reward;
  r.total_cost = fr.total_cost;
  r.reward = scale_.scale * static_cast<double>(fr.reward) + scale_.offset;
  r.closest_demo = fr.closest_reference;
  r.iterations = fr.iterations;
  r.converged = fr.converged;
  return r;
}

FrameStatus RewardPipeline::episode_ot_rewards(std::span<OtScalar> out) const {
  if (!initialized_) return FrameStatus::kNotInitialized;
  if (out.size() < static_cast<std::size_t>(frame_count())) return FrameStatus::kCapacityExceeded;
  if (frame_count() == 0) return FrameStatus::kOk;
  return stream_.frame_rewards(stream_.closest_reference(), out) == ot::OtStatus::kOk ? FrameStatus::kOk
                                                                                      : FrameStatus::kOtFailure;
}

FrameStatus RewardPipeline::episode_rewards(std::span<double> out) const {
  if (!initialized_) return FrameStatus::kNotInitialized;
  const std::size_t n = static_cast<std::size_t>(frame_count());
  if (out.size() < n) return FrameStatus::kCapacityExceeded;
  const FrameStatus s = episode_ot_rewards(reward_scratch_);
  if (s != FrameStatus::kOk) return s;
  for (std::size_t t = 0; t < n; ++t) out[t] = scale_.scale * static_cast<double>(reward_scratch_[t]) + scale_.offset;
  return FrameStatus::kOk;
}

std::span<const float> RewardPipeline::embedding(int t) const {
  return std::span<const float>(episode_embeddings_).subspan(static_cast<std::size_t>(t) * dim_, dim_);
}

}  // namespace rapl::reward
