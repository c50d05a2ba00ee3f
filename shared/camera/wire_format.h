#pragma once
/// @file
/// The HIL camera wire protocol, version 1.0: how a simulated camera (hil/camera, rapl-hil-camera)
/// hands rendered frames to the robot runtime (firmware/frames/socket_camera_source.h) over a
/// stream socket, across the process boundary ARCHITECTURE.md section 2 requires. Defined once
/// here for both the encoder (camera_encoder.h) and the bounds-checked reader
/// (camera_stream_reader.h). docs/camera.md describes it byte by byte.
///
/// A stream is a 16-byte stream header, then messages, each an 8-byte message header (type,
/// payload size) and its payload:
///
///   stream header  episode-begin  frame  frame ...  episode-end  episode-begin ...  end-of-stream
///
/// Every integer and float is little-endian (IEEE 754 doubles). Sizes that matter to a reader
/// (header and payload sizes, offsets of fields) are the constants below, so tests and other
/// writers do not re-derive them.
#include <cstddef>
#include <cstdint>
#include <string>

namespace rapl::camera {

/// "RAPLCAM" and a NUL: the first 8 bytes of every stream.
inline constexpr char kMagic[8] = {'R', 'A', 'P', 'L', 'C', 'A', 'M', '\0'};
/// A reader refuses a newer major version; a newer minor version only adds message types, which
/// a reader of an older minor skips (it rejects unknown types in a stream of its own minor).
inline constexpr std::uint16_t kMajorVersion = 1;
inline constexpr std::uint16_t kMinorVersion = 0;

/// Stream header: magic[8], u16 major, u16 minor, u32 header_bytes (16 in 1.0; a later minor
/// may append fields, which an older reader skips).
inline constexpr std::size_t kStreamHeaderBytes = 16;
inline constexpr std::size_t kMaxStreamHeaderBytes = 4096;

/// Message header: u32 type, u32 payload_bytes.
inline constexpr std::size_t kMessageHeaderBytes = 8;

enum class MessageType : std::uint32_t {
  kEpisodeBegin = 1,
  kFrame = 2,
  kEpisodeEnd = 3,
  kEndOfStream = 4,
};
const char* to_string(MessageType t);

/// Channel order of 3- and 4-channel pixels (the same values as firmware/frames PixelOrder).
enum class WirePixelOrder : std::uint8_t { kBgr = 0, kRgb = 1 };

/// Frame flags (u8); other bits must be 0.
inline constexpr std::uint8_t kFlagHasGtReward = 0x01;

/// Episode-begin payload: u64 episode (0, 1, 2, ... in stream order), u32 id_bytes, u32 reserved
/// (0), then id_bytes of the episode's id (UTF-8, no terminator), e.g. "ep-0003 skirt".
inline constexpr std::size_t kEpisodeBeginFixedBytes = 16;
inline constexpr std::size_t kMaxEpisodeIdBytes = 256;

/// Frame payload: the fixed part below, then height rows of width * channels bytes, no padding.
///   0 i64 index          stream-wide frame number: +1 per frame the camera rendered, so a gap
///                        means the camera dropped frames for a slow reader
///   8 f64 timestamp_s    seconds since the stream's start (simulated time)
///  16 u32 width          pixels
///  20 u32 height         pixels
///  24 u8  channels       1, 3 or 4
///  25 u8  pixel_order    WirePixelOrder
///  26 u8  flags          kFlagHasGtReward
///  27 u8  reserved       0
///  28 u32 episode_frame  position in the episode (from 0; gaps as for index)
///  32 f64 gt_reward      ground-truth reward of the frame's state (meaningful only with
///                        kFlagHasGtReward): an evaluation side channel, never a runtime input
inline constexpr std::size_t kFrameFixedBytes = 40;
namespace frame_offset {
inline constexpr std::size_t kIndex = 0, kTimestamp = 8, kWidth = 16, kHeight = 20, kChannels = 24,
                             kPixelOrder = 25, kFlags = 26, kReserved = 27, kEpisodeFrame = 28, kGtReward = 32;
}

/// Episode-end payload: u64 episode, u64 frames_rendered, u64 frames_dropped (by the camera,
/// never sent); frames_rendered = frames sent + frames_dropped.
inline constexpr std::size_t kEpisodeEndBytes = 24;
/// End-of-stream payload: u64 episodes, u64 frames_rendered, u64 frames_dropped (stream totals).
inline constexpr std::size_t kEndOfStreamBytes = 24;

/// Bounds a reader enforces before it allocates or trusts a size.
struct Limits {
  std::uint32_t max_width = 4096;   ///< pixels
  std::uint32_t max_height = 4096;  ///< pixels
  std::uint32_t max_channels = 4;
};
/// Payload bytes of a frame of this size (fixed part + pixels).
inline std::size_t frame_payload_bytes(std::uint32_t width, std::uint32_t height, std::uint32_t channels) {
  return kFrameFixedBytes + static_cast<std::size_t>(width) * height * channels;
}

/// What the messages carry, decoded.
struct EpisodeBegin {
  std::uint64_t episode = 0;
  std::string id;
};
struct FrameHeader {
  std::int64_t index = 0;
  double timestamp_s = 0;            ///< seconds since the stream's start
  std::uint32_t width = 0, height = 0, channels = 0;  ///< pixels, pixels, values per pixel
  WirePixelOrder order = WirePixelOrder::kBgr;
  bool has_gt_reward = false;
  std::uint32_t episode_frame = 0;
  double gt_reward = 0;              ///< evaluation only
};
struct EpisodeEnd {
  std::uint64_t episode = 0;
  std::uint64_t frames_rendered = 0;
  std::uint64_t frames_dropped = 0;  ///< by the camera
};
struct EndOfStream {
  std::uint64_t episodes = 0;
  std::uint64_t frames_rendered = 0;
  std::uint64_t frames_dropped = 0;
};

}  // namespace rapl::camera
