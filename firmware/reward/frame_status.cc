#include "firmware/reward/frame_status.h"

namespace rapl::reward {

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kNotInitialized: return "not_initialized";
    case FrameStatus::kBadFrame: return "bad_frame";
    case FrameStatus::kBadPixelType: return "bad_pixel_type";
    case FrameStatus::kBadChannelCount: return "bad_channel_count";
    case FrameStatus::kFrameTooLarge: return "frame_too_large";
    case FrameStatus::kConstantFrame: return "constant_frame";
    case FrameStatus::kNonFiniteEmbedding: return "non_finite_embedding";
    case FrameStatus::kDegenerateEmbedding: return "degenerate_embedding";
    case FrameStatus::kCapacityExceeded: return "capacity_exceeded";
    case FrameStatus::kOtFailure: return "ot_failure";
  }
  return "unknown";
}

const char* describe(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kNotInitialized: return "the reward pipeline is not initialised";
    case FrameStatus::kBadFrame: return "no pixel data, an empty size or a stride shorter than a row";
    case FrameStatus::kBadPixelType: return "pixels are not 8-bit";
    case FrameStatus::kBadChannelCount: return "the channel count differs from the artifact's input spec";
    case FrameStatus::kFrameTooLarge: return "the frame is larger than the runtime's preallocated maximum";
    case FrameStatus::kConstantFrame: return "the frame is constant (all black or blank): its embedding carries no information";
    case FrameStatus::kNonFiniteEmbedding: return "the encoder produced NaN or infinity";
    case FrameStatus::kDegenerateEmbedding: return "the embedding is the zero vector or clipped in every component";
    case FrameStatus::kCapacityExceeded: return "the episode already has ot.max_frames frames (reset for a new episode)";
    case FrameStatus::kOtFailure: return "the OT update failed numerically";
  }
  return "unknown status";
}

}  // namespace rapl::reward
