#pragma once
/// @file
/// The bounds-checked reader of the camera protocol (wire_format.h). It checks every size before
/// it reads or allocates, and the order of messages (episodes numbered 0, 1, ...; frames only
/// inside an episode, with increasing indices; the counts of episode-end and end-of-stream agree
/// with what arrived). Every refusal names the stream, the message number and, for frames, the
/// frame: "cam.sock: message 7 (frame 5, index 5): width 100000 outside [1, 4096]".
///
/// Usage:
///   rapl::camera::FdByteSource in(fd);                 // or MemoryByteSource for tests
///   rapl::camera::CameraStreamReader reader(in, "cam.sock");
///   rapl::camera::Message m;
///   rapl::camera::ReadResult r;
///   while ((r = reader.next(&m)) == rapl::camera::ReadResult::kMessage) use(m);
///   if (r == rapl::camera::ReadResult::kError) log(reader.error());
///
/// Not thread-safe; one thread reads.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shared/camera/wire_format.h"

namespace rapl::camera {

/// Where the bytes come from (a socket, memory).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Reads up to n bytes into dst. @return bytes read (> 0), 0 at the end of the stream, or < 0
  /// on an error (then *error says why).
  virtual long read_some(std::uint8_t* dst, std::size_t n, std::string* error) = 0;
};

/// Bytes in memory, returned at most `chunk` at a time (to exercise partial reads).
class MemoryByteSource : public ByteSource {
 public:
  explicit MemoryByteSource(std::span<const std::uint8_t> bytes, std::size_t chunk = 1 << 20)
      : bytes_(bytes), chunk_(chunk < 1 ? 1 : chunk) {}
  long read_some(std::uint8_t* dst, std::size_t n, std::string* error) override;

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t chunk_;
  std::size_t pos_ = 0;
};

enum class ReadResult {
  kMessage,      ///< *out holds the next message
  kEndOfStream,  ///< the end-of-stream message was read (and every later call says so again)
  kError,        ///< error() says what failed; the stream cannot be resumed
};

/// One decoded message: `type` says which member is meaningful.
struct Message {
  MessageType type = MessageType::kEndOfStream;
  EpisodeBegin begin;
  FrameHeader frame;
  /// Frame pixels, height rows of width * channels bytes; valid until the next call of next().
  std::span<const std::uint8_t> pixels;
  EpisodeEnd end;
  EndOfStream eos;
};

class CameraStreamReader {
 public:
  /// `name` (a socket path, a file) starts every error message. `in` must outlive the reader.
  CameraStreamReader(ByteSource& in, std::string name, const Limits& limits = {});

  /// Reads and checks the stream header (next() does it on its first call otherwise).
  /// @return false on a bad header; error() says why (wrong magic, newer major version, ...).
  bool read_header();
  ReadResult next(Message* out);

  const std::string& error() const { return error_; }
  std::uint16_t major_version() const { return major_; }
  std::uint16_t minor_version() const { return minor_; }
  std::int64_t messages_read() const { return messages_; }
  std::int64_t frames_read() const { return frames_; }

 private:
  enum class Fill { kOk, kCleanEnd, kTruncated, kIoError };
  Fill fill(std::uint8_t* dst, std::size_t n, std::size_t* got);
  ReadResult fail(const std::string& what);
  std::string where() const;
  bool read_payload(std::uint8_t* dst, std::size_t n, const char* part);
  bool skip_payload(std::size_t n);
  ReadResult read_episode_begin(std::uint32_t payload_bytes, Message* out);
  ReadResult read_frame(std::uint32_t payload_bytes, Message* out);
  ReadResult read_episode_end(std::uint32_t payload_bytes, Message* out);
  ReadResult read_end_of_stream(std::uint32_t payload_bytes, Message* out);
  std::string check_frame_order(const FrameHeader& h) const;

  ByteSource& in_;
  std::string name_;
  Limits limits_;
  std::string error_;
  std::string io_error_;
  bool header_read_ = false, failed_ = false, ended_ = false;
  std::uint16_t major_ = 0, minor_ = 0;
  std::int64_t messages_ = 0, frames_ = 0;  // complete messages and frames read
  MessageType current_type_ = MessageType::kFrame;
  std::uint32_t current_raw_type_ = 0;
  std::int64_t current_index_ = -1;         // index of the frame being read, once known
  // Sequence state.
  bool in_episode_ = false;
  std::uint64_t episodes_begun_ = 0;
  std::int64_t last_index_ = -1, last_episode_frame_ = -1;
  std::uint64_t episode_frames_ = 0;        // frames received in the open episode
  std::uint64_t rendered_total_ = 0, dropped_total_ = 0;
  std::vector<std::uint8_t> pixels_;        // reused between frames
};

}  // namespace rapl::camera
