#pragma once
/// @file
/// Why the reward pipeline accepted or refused a frame. A refused frame gets no reward (never a
/// made-up one) and leaves the episode's state unchanged; the caller logs the reason and goes on.

namespace rapl::reward {

enum class FrameStatus {
  kOk = 0,
  kNotInitialized,       ///< push_frame before a successful init()
  kBadFrame,             ///< null data, width or height < 1, or a stride shorter than a row
  kBadPixelType,         ///< not 8 bits per channel value
  kBadChannelCount,      ///< channels differ from the artifact's input spec
  kFrameTooLarge,        ///< wider or taller than PipelineOptions::max_frame_width/height
  kConstantFrame,        ///< (nearly) every pixel equal: all black, covered lens, blank stream
  kNonFiniteEmbedding,   ///< the encoder's dequantized output holds NaN or infinity
  kDegenerateEmbedding,  ///< the embedding is the zero vector or every component is clipped
  kCapacityExceeded,     ///< the episode already holds ot.max_frames frames: reset() first
  kOtFailure,            ///< the OT update failed numerically; the frame was not added
};

/// Stable snake_case name for logs and JSON, e.g. "constant_frame".
const char* to_string(FrameStatus status);
/// One sentence saying why the frame was refused (a static string, never null).
const char* describe(FrameStatus status);

}  // namespace rapl::reward
