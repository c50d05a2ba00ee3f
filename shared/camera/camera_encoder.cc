#include "shared/camera/camera_encoder.h"

#include <cmath>

#include "shared/camera/little_endian.h"

namespace rapl::camera {

const char* to_string(MessageType t) {
  switch (t) {
    case MessageType::kEpisodeBegin: return "episode-begin";
    case MessageType::kFrame: return "frame";
    case MessageType::kEpisodeEnd: return "episode-end";
    case MessageType::kEndOfStream: return "end-of-stream";
  }
  return "unknown";
}

namespace {

void put_message_header(std::vector<std::uint8_t>* out, MessageType type, std::size_t payload_bytes) {
  le::put_u32(out, static_cast<std::uint32_t>(type));
  le::put_u32(out, static_cast<std::uint32_t>(payload_bytes));
}

}  // namespace

void append_stream_header(std::vector<std::uint8_t>* out, std::uint16_t major, std::uint16_t minor) {
  out->insert(out->end(), kMagic, kMagic + sizeof kMagic);
  le::put_u16(out, major);
  le::put_u16(out, minor);
  le::put_u32(out, static_cast<std::uint32_t>(kStreamHeaderBytes));
}

bool append_episode_begin(std::vector<std::uint8_t>* out, const EpisodeBegin& m, std::string* error) {
  if (m.id.size() > kMaxEpisodeIdBytes) {
    *error = "episode id of " + std::to_string(m.id.size()) + " bytes is longer than " +
             std::to_string(kMaxEpisodeIdBytes);
    return false;
  }
  put_message_header(out, MessageType::kEpisodeBegin, kEpisodeBeginFixedBytes + m.id.size());
  le::put_u64(out, m.episode);
  le::put_u32(out, static_cast<std::uint32_t>(m.id.size()));
  le::put_u32(out, 0);
  out->insert(out->end(), m.id.begin(), m.id.end());
  return true;
}

std::string check_frame_header(const FrameHeader& h, const Limits& limits) {
  if (h.width < 1 || h.width > limits.max_width)
    return "width " + std::to_string(h.width) + " outside [1, " + std::to_string(limits.max_width) + "]";
  if (h.height < 1 || h.height > limits.max_height)
    return "height " + std::to_string(h.height) + " outside [1, " + std::to_string(limits.max_height) + "]";
  if ((h.channels != 1 && h.channels != 3 && h.channels != 4) || h.channels > limits.max_channels)
    return "channels " + std::to_string(h.channels) + " (valid: 1, 3, 4 up to " +
           std::to_string(limits.max_channels) + ")";
  if (h.order != WirePixelOrder::kBgr && h.order != WirePixelOrder::kRgb)
    return "pixel order " + std::to_string(static_cast<int>(h.order)) + " (valid: 0 BGR, 1 RGB)";
  if (h.index < 0) return "negative frame index " + std::to_string(h.index);
  if (!std::isfinite(h.timestamp_s)) return "timestamp is not finite";
  if (h.has_gt_reward && !std::isfinite(h.gt_reward)) return "GT reward is not finite";
  return {};
}

bool append_frame(std::vector<std::uint8_t>* out, const FrameHeader& h, const std::uint8_t* pixels,
                  std::size_t stride_bytes, const Limits& limits, std::string* error) {
  *error = check_frame_header(h, limits);
  const std::size_t row_bytes = static_cast<std::size_t>(h.width) * h.channels;
  if (error->empty() && (pixels == nullptr || stride_bytes < row_bytes))
    *error = "no pixels or a row stride of " + std::to_string(stride_bytes) + " bytes < " + std::to_string(row_bytes);
  if (!error->empty()) return false;
  put_message_header(out, MessageType::kFrame, frame_payload_bytes(h.width, h.height, h.channels));
  le::put_u64(out, static_cast<std::uint64_t>(h.index));
  le::put_f64(out, h.timestamp_s);
  le::put_u32(out, h.width);
  le::put_u32(out, h.height);
  le::put_u8(out, static_cast<std::uint8_t>(h.channels));
  le::put_u8(out, static_cast<std::uint8_t>(h.order));
  le::put_u8(out, h.has_gt_reward ? kFlagHasGtReward : 0);
  le::put_u8(out, 0);
  le::put_u32(out, h.episode_frame);
  le::put_f64(out, h.has_gt_reward ? h.gt_reward : 0.0);
  for (std::uint32_t y = 0; y < h.height; ++y) {
    const std::uint8_t* row = pixels + y * stride_bytes;
    out->insert(out->end(), row, row + row_bytes);
  }
  return true;
}

void append_episode_end(std::vector<std::uint8_t>* out, const EpisodeEnd& m) {
  put_message_header(out, MessageType::kEpisodeEnd, kEpisodeEndBytes);
  le::put_u64(out, m.episode);
  le::put_u64(out, m.frames_rendered);
  le::put_u64(out, m.frames_dropped);
}

void append_end_of_stream(std::vector<std::uint8_t>* out, const EndOfStream& m) {
  put_message_header(out, MessageType::kEndOfStream, kEndOfStreamBytes);
  le::put_u64(out, m.episodes);
  le::put_u64(out, m.frames_rendered);
  le::put_u64(out, m.frames_dropped);
}

}  // namespace rapl::camera
