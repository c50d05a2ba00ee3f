#include "shared/camera/camera_stream_reader.h"

#include <algorithm>
#include <cstring>

#include "shared/camera/camera_encoder.h"
#include "shared/camera/little_endian.h"

namespace rapl::camera {

long MemoryByteSource::read_some(std::uint8_t* dst, std::size_t n, std::string*) {
  const std::size_t k = std::min({n, chunk_, bytes_.size() - pos_});
  if (k == 0) return 0;  // memcpy must not see the null data() of an empty span
  std::memcpy(dst, bytes_.data() + pos_, k);
  pos_ += k;
  return static_cast<long>(k);
}

CameraStreamReader::CameraStreamReader(ByteSource& in, std::string name, const Limits& limits)
    : in_(in), name_(std::move(name)), limits_(limits) {}

CameraStreamReader::Fill CameraStreamReader::fill(std::uint8_t* dst, std::size_t n, std::size_t* got) {
  *got = 0;
  while (*got < n) {
    const long k = in_.read_some(dst + *got, n - *got, &io_error_);
    if (k < 0) return Fill::kIoError;
    if (k == 0) return *got == 0 ? Fill::kCleanEnd : Fill::kTruncated;
    *got += static_cast<std::size_t>(k);
  }
  return Fill::kOk;
}

std::string CameraStreamReader::where() const {
  std::string w = "message " + std::to_string(messages_) + " (";
  if (current_raw_type_ == static_cast<std::uint32_t>(MessageType::kFrame)) {
    w += "frame " + std::to_string(frames_);
    if (current_index_ >= 0) w += ", index " + std::to_string(current_index_);
  } else if (current_raw_type_ >= 1 && current_raw_type_ <= 4) {
    w += to_string(current_type_);
  } else {
    w += "type " + std::to_string(current_raw_type_);
  }
  return w + ")";
}

ReadResult CameraStreamReader::fail(const std::string& what) {
  failed_ = true;
  error_ = name_ + ": " + what;
  return ReadResult::kError;
}

bool CameraStreamReader::read_payload(std::uint8_t* dst, std::size_t n, const char* part) {
  std::size_t got = 0;
  const Fill f = fill(dst, n, &got);
  if (f == Fill::kOk) return true;
  if (f == Fill::kIoError)
    fail(where() + ": read error: " + io_error_);
  else
    fail(where() + ": truncated: " + part + " ends after " + std::to_string(got) + " of " + std::to_string(n) +
         " bytes");
  return false;
}

bool CameraStreamReader::skip_payload(std::size_t n) {
  std::uint8_t scratch[4096];
  while (n > 0) {
    const std::size_t k = std::min(n, sizeof scratch);
    if (!read_payload(scratch, k, "payload")) return false;
    n -= k;
  }
  return true;
}

bool CameraStreamReader::read_header() {
  if (header_read_) return !failed_;
  header_read_ = true;
  std::uint8_t h[kStreamHeaderBytes];
  std::size_t got = 0;
  const Fill f = fill(h, sizeof h, &got);
  if (f == Fill::kIoError) return fail("read error in the stream header: " + io_error_), false;
  if (f != Fill::kOk)
    return fail("truncated stream header: " + std::to_string(got) + " of " + std::to_string(kStreamHeaderBytes) +
                " bytes (not a camera stream, or the camera closed at once)"),
           false;
  if (std::memcmp(h, kMagic, sizeof kMagic) != 0) return fail("bad magic: not a RAPL camera stream"), false;
  major_ = le::get_u16(h + 8);
  minor_ = le::get_u16(h + 10);
  const std::uint32_t header_bytes = le::get_u32(h + 12);
  if (major_ != kMajorVersion)
    return fail("camera protocol version " + std::to_string(major_) + "." + std::to_string(minor_) +
                " is not supported (this reader speaks major version " + std::to_string(kMajorVersion) + ")"),
           false;
  if (header_bytes < kStreamHeaderBytes || header_bytes > kMaxStreamHeaderBytes)
    return fail("stream header claims " + std::to_string(header_bytes) + " bytes (valid: " +
                std::to_string(kStreamHeaderBytes) + " to " + std::to_string(kMaxStreamHeaderBytes) + ")"),
           false;
  // A later minor version may append header fields: skip them.
  std::vector<std::uint8_t> extra(header_bytes - kStreamHeaderBytes);
  if (!extra.empty() && fill(extra.data(), extra.size(), &got) != Fill::kOk)
    return fail("truncated stream header: its extension ends early"), false;
  return true;
}

ReadResult CameraStreamReader::next(Message* out) {
  if (ended_) return ReadResult::kEndOfStream;
  if (failed_) return ReadResult::kError;
  if (!read_header()) return ReadResult::kError;
  current_raw_type_ = 0;
  current_index_ = -1;
  std::uint8_t h[kMessageHeaderBytes];
  std::size_t got = 0;
  const Fill f = fill(h, sizeof h, &got);
  if (f == Fill::kCleanEnd)
    return fail("stream ended after " + std::to_string(messages_) +
                " messages without end-of-stream (the camera stopped or the connection broke)");
  if (f == Fill::kIoError) return fail("message " + std::to_string(messages_) + ": read error: " + io_error_);
  if (f == Fill::kTruncated)
    return fail("message " + std::to_string(messages_) + ": truncated: message header ends after " +
                std::to_string(got) + " of " + std::to_string(kMessageHeaderBytes) + " bytes");
  current_raw_type_ = le::get_u32(h);
  current_type_ = static_cast<MessageType>(current_raw_type_);
  const std::uint32_t payload = le::get_u32(h + 4);
  const std::size_t max_payload = frame_payload_bytes(limits_.max_width, limits_.max_height, limits_.max_channels);
  if (payload > max_payload)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes exceeds the limit of " +
                std::to_string(max_payload));
  ReadResult r;
  switch (current_type_) {
    case MessageType::kEpisodeBegin: r = read_episode_begin(payload, out); break;
    case MessageType::kFrame: r = read_frame(payload, out); break;
    case MessageType::kEpisodeEnd: r = read_episode_end(payload, out); break;
    case MessageType::kEndOfStream: r = read_end_of_stream(payload, out); break;
    default:
      // Unknown types are what a newer minor version adds: skip them there, refuse them otherwise.
      if (minor_ <= kMinorVersion)
        return fail(where() + ": unknown message type " + std::to_string(current_raw_type_) + " in a version " +
                    std::to_string(major_) + "." + std::to_string(minor_) + " stream");
      if (!skip_payload(payload)) return ReadResult::kError;
      ++messages_;
      return next(out);
  }
  if (r != ReadResult::kError) ++messages_;
  return r;
}

ReadResult CameraStreamReader::read_episode_begin(std::uint32_t payload, Message* out) {
  if (payload < kEpisodeBeginFixedBytes || payload > kEpisodeBeginFixedBytes + kMaxEpisodeIdBytes)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes (valid: " +
                std::to_string(kEpisodeBeginFixedBytes) + " to " +
                std::to_string(kEpisodeBeginFixedBytes + kMaxEpisodeIdBytes) + ")");
  std::uint8_t p[kEpisodeBeginFixedBytes + kMaxEpisodeIdBytes];
  if (!read_payload(p, payload, "payload")) return ReadResult::kError;
  const std::uint64_t episode = le::get_u64(p);
  const std::uint32_t id_bytes = le::get_u32(p + 8);
  if (id_bytes != payload - kEpisodeBeginFixedBytes)
    return fail(where() + ": episode id of " + std::to_string(id_bytes) + " bytes in a payload that holds " +
                std::to_string(payload - kEpisodeBeginFixedBytes));
  if (le::get_u32(p + 12) != 0) return fail(where() + ": reserved field is not 0");
  if (in_episode_)
    return fail(where() + ": episode " + std::to_string(episode) + " begins before episode " +
                std::to_string(episodes_begun_ - 1) + " ended");
  if (episode != episodes_begun_)
    return fail(where() + ": episode " + std::to_string(episode) + " out of order (expected " +
                std::to_string(episodes_begun_) + ")");
  in_episode_ = true;
  ++episodes_begun_;
  episode_frames_ = 0;
  last_episode_frame_ = -1;
  out->type = MessageType::kEpisodeBegin;
  out->begin.episode = episode;
  out->begin.id.assign(reinterpret_cast<const char*>(p + kEpisodeBeginFixedBytes), id_bytes);
  return ReadResult::kMessage;
}

std::string CameraStreamReader::check_frame_order(const FrameHeader& h) const {
  if (!in_episode_) return "frame outside an episode (no episode-begin before it)";
  if (h.index <= last_index_)
    return "frame index " + std::to_string(h.index) + " does not increase (previous " + std::to_string(last_index_) + ")";
  if (static_cast<std::int64_t>(h.episode_frame) <= last_episode_frame_)
    return "episode frame " + std::to_string(h.episode_frame) + " does not increase (previous " +
           std::to_string(last_episode_frame_) + ")";
  return {};
}

ReadResult CameraStreamReader::read_frame(std::uint32_t payload, Message* out) {
  if (payload < kFrameFixedBytes)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes is shorter than a frame header (" +
                std::to_string(kFrameFixedBytes) + ")");
  std::uint8_t p[kFrameFixedBytes];
  if (!read_payload(p, kFrameFixedBytes, "frame header")) return ReadResult::kError;
  FrameHeader h;
  h.index = static_cast<std::int64_t>(le::get_u64(p + frame_offset::kIndex));
  current_index_ = h.index >= 0 ? h.index : -1;
  h.timestamp_s = le::get_f64(p + frame_offset::kTimestamp);
  h.width = le::get_u32(p + frame_offset::kWidth);
  h.height = le::get_u32(p + frame_offset::kHeight);
  h.channels = p[frame_offset::kChannels];
  h.order = static_cast<WirePixelOrder>(p[frame_offset::kPixelOrder]);
  const std::uint8_t flags = p[frame_offset::kFlags];
  h.has_gt_reward = (flags & kFlagHasGtReward) != 0;
  h.episode_frame = le::get_u32(p + frame_offset::kEpisodeFrame);
  h.gt_reward = le::get_f64(p + frame_offset::kGtReward);
  if ((flags & ~kFlagHasGtReward) != 0) return fail(where() + ": unknown flag bits " + std::to_string(flags));
  if (p[frame_offset::kReserved] != 0) return fail(where() + ": reserved field is not 0");
  std::string bad = check_frame_header(h, limits_);
  if (bad.empty()) bad = check_frame_order(h);
  if (!bad.empty()) return fail(where() + ": " + bad);
  const std::size_t expected = frame_payload_bytes(h.width, h.height, h.channels);
  if (payload != expected)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes, a " + std::to_string(h.width) + "x" +
                std::to_string(h.height) + "x" + std::to_string(h.channels) + " frame needs " + std::to_string(expected));
  pixels_.resize(expected - kFrameFixedBytes);  // keeps its capacity: no allocation once sized
  if (!read_payload(pixels_.data(), pixels_.size(), "pixels")) return ReadResult::kError;
  last_index_ = h.index;
  last_episode_frame_ = h.episode_frame;
  ++episode_frames_;
  ++frames_;
  out->type = MessageType::kFrame;
  out->frame = h;
  out->pixels = std::span<const std::uint8_t>(pixels_.data(), pixels_.size());
  return ReadResult::kMessage;
}

ReadResult CameraStreamReader::read_episode_end(std::uint32_t payload, Message* out) {
  if (payload != kEpisodeEndBytes)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes (expected " +
                std::to_string(kEpisodeEndBytes) + ")");
  std::uint8_t p[kEpisodeEndBytes];
  if (!read_payload(p, sizeof p, "payload")) return ReadResult::kError;
  EpisodeEnd e{le::get_u64(p), le::get_u64(p + 8), le::get_u64(p + 16)};
  if (!in_episode_ || e.episode + 1 != episodes_begun_)
    return fail(where() + ": end of episode " + std::to_string(e.episode) + ", which is not the open episode");
  // What the camera rendered was either sent (and counted here) or dropped by the camera.
  if (e.frames_dropped > e.frames_rendered || e.frames_rendered - e.frames_dropped != episode_frames_)
    return fail(where() + ": episode " + std::to_string(e.episode) + " claims " + std::to_string(e.frames_rendered) +
                " frames rendered and " + std::to_string(e.frames_dropped) + " dropped, but " +
                std::to_string(episode_frames_) + " arrived");
  in_episode_ = false;
  rendered_total_ += e.frames_rendered;
  dropped_total_ += e.frames_dropped;
  out->type = MessageType::kEpisodeEnd;
  out->end = e;
  return ReadResult::kMessage;
}

ReadResult CameraStreamReader::read_end_of_stream(std::uint32_t payload, Message* out) {
  if (payload != kEndOfStreamBytes)
    return fail(where() + ": payload of " + std::to_string(payload) + " bytes (expected " +
                std::to_string(kEndOfStreamBytes) + ")");
  std::uint8_t p[kEndOfStreamBytes];
  if (!read_payload(p, sizeof p, "payload")) return ReadResult::kError;
  EndOfStream e{le::get_u64(p), le::get_u64(p + 8), le::get_u64(p + 16)};
  if (in_episode_) return fail(where() + ": end of stream inside episode " + std::to_string(episodes_begun_ - 1));
  if (e.episodes != episodes_begun_ || e.frames_rendered != rendered_total_ || e.frames_dropped != dropped_total_)
    return fail(where() + ": totals (" + std::to_string(e.episodes) + " episodes, " +
                std::to_string(e.frames_rendered) + " rendered, " + std::to_string(e.frames_dropped) +
                " dropped) differ from the stream's (" + std::to_string(episodes_begun_) + ", " +
                std::to_string(rendered_total_) + ", " + std::to_string(dropped_total_) + ")");
  ended_ = true;
  out->type = MessageType::kEndOfStream;
  out->eos = e;
  return ReadResult::kEndOfStream;
}

}  // namespace rapl::camera
