// The camera protocol (shared/camera, docs/camera.md): encoder -> reader round trips, and every
// refusal of the reader, each with the message/frame it names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "shared/camera/camera_encoder.h"
#include "shared/camera/camera_stream_reader.h"
#include "shared/camera/little_endian.h"
#include "shared/random/rng.h"

namespace rapl::camera {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Pixels of a w x h x c frame with a row stride of `stride` bytes (padding filled with 0xEE).
Bytes test_pixels(std::uint32_t w, std::uint32_t h, std::uint32_t c, std::size_t stride, int seed) {
  Bytes p(stride * h, 0xEE);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w * c; ++x) p[y * stride + x] = static_cast<std::uint8_t>(seed * 31 + y * 7 + x);
  return p;
}

FrameHeader header(std::int64_t index, std::uint32_t episode_frame, std::uint32_t w = 8, std::uint32_t h = 6,
                   std::uint32_t c = 3) {
  FrameHeader f;
  f.index = index;
  f.timestamp_s = index / 8.0;
  f.width = w;
  f.height = h;
  f.channels = c;
  f.episode_frame = episode_frame;
  f.has_gt_reward = true;
  f.gt_reward = -0.25 * index;
  return f;
}

void add_frame(Bytes* s, const FrameHeader& h, std::size_t stride = 0, int seed = 0) {
  if (stride == 0) stride = h.width * h.channels;
  const Bytes px = test_pixels(h.width, h.height, h.channels, stride, seed);
  std::string err;
  ASSERT_TRUE(append_frame(s, h, px.data(), stride, {}, &err)) << err;
}

void add_begin(Bytes* s, std::uint64_t episode, const std::string& id) {
  std::string err;
  ASSERT_TRUE(append_episode_begin(s, {episode, id}, &err)) << err;
}

// A valid stream: episode 0 with 3 frames (one of them not sent: index 2 missing, counted as
// dropped by the camera), episode 1 with a grey and an RGBA frame, then end-of-stream.
Bytes valid_stream() {
  Bytes s;
  append_stream_header(&s);
  add_begin(&s, 0, "ep-0000 skirt");
  add_frame(&s, header(0, 0), 8 * 3 + 5, 0);  // a padded stride: packed on the wire
  add_frame(&s, header(1, 1), 0, 1);
  add_frame(&s, header(3, 3), 0, 3);
  append_episode_end(&s, {0, 4, 1});
  add_begin(&s, 1, "ep-0001 through");
  FrameHeader grey = header(4, 0, 5, 4, 1);
  grey.has_gt_reward = false;
  add_frame(&s, grey, 0, 4);
  FrameHeader rgba = header(5, 1, 3, 2, 4);
  rgba.order = WirePixelOrder::kRgb;
  add_frame(&s, rgba, 0, 5);
  append_episode_end(&s, {1, 2, 0});
  append_end_of_stream(&s, {2, 6, 1});
  return s;
}

// Offset of message k (0-based, after the stream header) in a stream.
std::size_t message_offset(const Bytes& s, int k) {
  std::size_t at = kStreamHeaderBytes;
  for (int i = 0; i < k; ++i) at += kMessageHeaderBytes + le::get_u32(&s[at + 4]);
  return at;
}

// Reads the whole stream; returns the reader's error ("" if it reached end-of-stream). Messages go
// to *out and a copy of each frame's pixels (empty for other messages) to *pixels.
std::string read_all(const Bytes& s, std::vector<Message>* out = nullptr, std::size_t chunk = 1 << 20,
                     std::vector<Bytes>* pixels = nullptr) {
  MemoryByteSource in(s, chunk);
  CameraStreamReader r(in, "cam.sock");
  Message m;
  ReadResult res;
  while ((res = r.next(&m)) == ReadResult::kMessage) {
    if (pixels) pixels->emplace_back(m.pixels.begin(), m.pixels.end());
    m.pixels = {};  // points into the reader's buffer, valid until the next call only
    if (out) out->push_back(m);
  }
  return res == ReadResult::kEndOfStream ? std::string() : r.error();
}

TEST(CameraProtocol, RoundTripKeepsEveryFieldAndPixel) {
  const Bytes s = valid_stream();
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{1} << 20}) {
    std::vector<Message> m;
    std::vector<Bytes> px;
    ASSERT_EQ(read_all(s, &m, chunk, &px), "") << "chunk " << chunk;
    ASSERT_EQ(m.size(), 9u);
    EXPECT_EQ(m[0].type, MessageType::kEpisodeBegin);
    EXPECT_EQ(m[0].begin.id, "ep-0000 skirt");
    EXPECT_EQ(m[1].type, MessageType::kFrame);
    EXPECT_EQ(m[1].frame.index, 0);
    EXPECT_EQ(m[3].frame.index, 3);
    EXPECT_EQ(m[3].frame.episode_frame, 3u);
    EXPECT_DOUBLE_EQ(m[3].frame.timestamp_s, 3 / 8.0);
    EXPECT_TRUE(m[3].frame.has_gt_reward);
    EXPECT_DOUBLE_EQ(m[3].frame.gt_reward, -0.75);
    // The padded frame arrives packed, row for row.
    const Bytes padded = test_pixels(8, 6, 3, 8 * 3 + 5, 0), packed = test_pixels(8, 6, 3, 8 * 3, 0);
    EXPECT_EQ(px[1], packed);
    EXPECT_NE(padded.size(), packed.size());
    EXPECT_EQ(m[4].type, MessageType::kEpisodeEnd);
    EXPECT_EQ(m[4].end.frames_rendered, 4u);
    EXPECT_EQ(m[4].end.frames_dropped, 1u);
    EXPECT_EQ(m[5].begin.episode, 1u);
    EXPECT_FALSE(m[6].frame.has_gt_reward);
    EXPECT_EQ(m[6].frame.channels, 1u);
    EXPECT_EQ(m[7].frame.channels, 4u);
    EXPECT_EQ(m[7].frame.order, WirePixelOrder::kRgb);
    const Bytes rgba = test_pixels(3, 2, 4, 12, 5);
    EXPECT_EQ(px[7], rgba);
    EXPECT_TRUE(px[0].empty());
  }
}

TEST(CameraProtocol, StreamHeaderIsVersioned) {
  const Bytes s = valid_stream();
  MemoryByteSource in(s);
  CameraStreamReader r(in, "cam.sock");
  ASSERT_TRUE(r.read_header()) << r.error();
  EXPECT_EQ(r.major_version(), kMajorVersion);
  EXPECT_EQ(r.minor_version(), kMinorVersion);
  EXPECT_EQ(std::memcmp(s.data(), "RAPLCAM", 7), 0);
}

TEST(CameraProtocol, EveryTruncationIsReportedNeverGarbage) {
  const Bytes s = valid_stream();
  for (std::size_t n = 0; n < s.size(); ++n) {
    const std::string err = read_all(Bytes(s.begin(), s.begin() + static_cast<long>(n)));
    ASSERT_FALSE(err.empty()) << "prefix of " << n << " bytes read as a complete stream";
    EXPECT_TRUE(err.find("truncated") != std::string::npos || err.find("without end-of-stream") != std::string::npos)
        << n << ": " << err;
    EXPECT_EQ(err.rfind("cam.sock: ", 0), 0u) << err;
  }
  // Inside the pixels of frame 1 (message 2): named with its message, frame and index.
  const std::size_t cut = message_offset(s, 2) + kMessageHeaderBytes + kFrameFixedBytes + 10;
  EXPECT_EQ(read_all(Bytes(s.begin(), s.begin() + static_cast<long>(cut))),
            "cam.sock: message 2 (frame 1, index 1): truncated: pixels ends after 10 of 144 bytes");
  EXPECT_EQ(read_all(Bytes(s.begin(), s.begin() + static_cast<long>(message_offset(s, 3)))),
            "cam.sock: stream ended after 3 messages without end-of-stream (the camera stopped or the connection broke)");
}

TEST(CameraProtocol, RefusesWrongMagic) {
  Bytes s = valid_stream();
  s[0] = 'X';
  EXPECT_EQ(read_all(s), "cam.sock: bad magic: not a RAPL camera stream");
  EXPECT_EQ(read_all(Bytes(16, 0)), "cam.sock: bad magic: not a RAPL camera stream");
}

TEST(CameraProtocol, RefusesNewerMajorVersion) {
  Bytes s;
  append_stream_header(&s, 2, 0);
  EXPECT_EQ(read_all(s), "cam.sock: camera protocol version 2.0 is not supported (this reader speaks major version 1)");
  Bytes old;
  append_stream_header(&old, 0, 9);
  EXPECT_NE(read_all(old).find("version 0.9 is not supported"), std::string::npos);
}

TEST(CameraProtocol, NewerMinorVersionSkipsUnknownMessagesAndHeaderFields) {
  // A 1.1 stream with 8 extra header bytes and a message of an unknown type 9.
  Bytes s;
  append_stream_header(&s, 1, 1);
  s[12] = static_cast<std::uint8_t>(kStreamHeaderBytes + 8);
  s.insert(s.end(), 8, 0xAB);
  le::put_u32(&s, 9);
  le::put_u32(&s, 5);
  s.insert(s.end(), 5, 0x11);
  add_begin(&s, 0, "e");
  add_frame(&s, header(0, 0));
  append_episode_end(&s, {0, 1, 0});
  append_end_of_stream(&s, {1, 1, 0});
  std::vector<Message> m;
  EXPECT_EQ(read_all(s, &m), "");
  EXPECT_EQ(m.size(), 3u);
  // The same unknown type in a 1.0 stream is corruption.
  Bytes same;
  append_stream_header(&same);
  le::put_u32(&same, 9);
  le::put_u32(&same, 0);
  EXPECT_EQ(read_all(same), "cam.sock: message 0 (type 9): unknown message type 9 in a version 1.0 stream");
  Bytes bad_header;
  append_stream_header(&bad_header);
  bad_header[12] = 3;
  EXPECT_NE(read_all(bad_header).find("stream header claims 3 bytes"), std::string::npos);
}

// Overwrites a field of frame message `k` (message index) and returns the reader's error.
template <typename Patch>
std::string with_frame_patch(int k, Patch patch) {
  Bytes s = valid_stream();
  patch(&s[message_offset(s, k) + kMessageHeaderBytes]);
  return read_all(s);
}

void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(CameraProtocol, RefusesAbsurdSizes) {
  EXPECT_EQ(with_frame_patch(2, [](std::uint8_t* p) { put32(p + frame_offset::kWidth, 100000); }),
            "cam.sock: message 2 (frame 1, index 1): width 100000 outside [1, 4096]");
  EXPECT_EQ(with_frame_patch(2, [](std::uint8_t* p) { put32(p + frame_offset::kHeight, 0); }),
            "cam.sock: message 2 (frame 1, index 1): height 0 outside [1, 4096]");
  for (std::uint8_t c : {0, 2, 5, 255})
    EXPECT_NE(with_frame_patch(2, [c](std::uint8_t* p) { p[frame_offset::kChannels] = c; })
                  .find("message 2 (frame 1, index 1): channels " + std::to_string(c) + " (valid: 1, 3, 4"),
              std::string::npos);
  // A payload size beyond any legal frame is refused before anything is allocated or read.
  Bytes s = valid_stream();
  put32(&s[message_offset(s, 1) + 4], 0xFFFFFFFFu);
  EXPECT_EQ(read_all(s), "cam.sock: message 1 (frame 0): payload of 4294967295 bytes exceeds the limit of 67108904");
  // Sizes that are legal but disagree with the payload.
  Bytes m = valid_stream();
  put32(&m[message_offset(m, 1) + 4], 40 + 10);
  EXPECT_EQ(read_all(m), "cam.sock: message 1 (frame 0, index 0): payload of 50 bytes, a 8x6x3 frame needs 184");
  // A reader's own limits are honoured.
  const Bytes v = valid_stream();
  MemoryByteSource in(v);
  CameraStreamReader r(in, "cam.sock", Limits{4, 4096, 4});
  Message msg;
  EXPECT_EQ(r.next(&msg), ReadResult::kMessage);
  EXPECT_EQ(r.next(&msg), ReadResult::kError);
  EXPECT_EQ(r.error(), "cam.sock: message 1 (frame 0, index 0): width 8 outside [1, 4]");
}

TEST(CameraProtocol, RefusesCorruptedFields) {
  EXPECT_EQ(with_frame_patch(1, [](std::uint8_t* p) { p[frame_offset::kPixelOrder] = 7; }),
            "cam.sock: message 1 (frame 0, index 0): pixel order 7 (valid: 0 BGR, 1 RGB)");
  EXPECT_EQ(with_frame_patch(1, [](std::uint8_t* p) { p[frame_offset::kFlags] |= 0x80; }),
            "cam.sock: message 1 (frame 0, index 0): unknown flag bits 129");
  EXPECT_EQ(with_frame_patch(1, [](std::uint8_t* p) { p[frame_offset::kReserved] = 1; }),
            "cam.sock: message 1 (frame 0, index 0): reserved field is not 0");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto put_f64 = [](std::uint8_t* p, double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(bits >> (8 * i));
  };
  EXPECT_EQ(with_frame_patch(2, [&](std::uint8_t* p) { put_f64(p + frame_offset::kGtReward, nan); }),
            "cam.sock: message 2 (frame 1, index 1): GT reward is not finite");
  EXPECT_EQ(with_frame_patch(2, [&](std::uint8_t* p) { put_f64(p + frame_offset::kTimestamp, INFINITY); }),
            "cam.sock: message 2 (frame 1, index 1): timestamp is not finite");
  // Order: a repeated index, a repeated episode frame, an unknown message type.
  EXPECT_EQ(with_frame_patch(2, [](std::uint8_t* p) { p[frame_offset::kIndex] = 0; }),
            "cam.sock: message 2 (frame 1, index 0): frame index 0 does not increase (previous 0)");
  EXPECT_EQ(with_frame_patch(2, [](std::uint8_t* p) { put32(p + frame_offset::kEpisodeFrame, 0); }),
            "cam.sock: message 2 (frame 1, index 1): episode frame 0 does not increase (previous 0)");
  Bytes s = valid_stream();
  put32(&s[message_offset(s, 2)], 77);
  EXPECT_EQ(read_all(s), "cam.sock: message 2 (type 77): unknown message type 77 in a version 1.0 stream");
  // An episode id whose length disagrees with the payload; a non-zero reserved word.
  Bytes id = valid_stream();
  put32(&id[message_offset(id, 0) + kMessageHeaderBytes + 8], 3);
  EXPECT_EQ(read_all(id), "cam.sock: message 0 (episode-begin): episode id of 3 bytes in a payload that holds 13");
  Bytes res = valid_stream();
  res[message_offset(res, 0) + kMessageHeaderBytes + 12] = 1;
  EXPECT_EQ(read_all(res), "cam.sock: message 0 (episode-begin): reserved field is not 0");
}

TEST(CameraProtocol, RefusesMessagesOutOfOrder) {
  auto stream = [](auto body) {
    Bytes s;
    append_stream_header(&s);
    body(&s);
    return read_all(s);
  };
  EXPECT_EQ(stream([](Bytes* s) { add_frame(s, header(0, 0)); }),
            "cam.sock: message 0 (frame 0, index 0): frame outside an episode (no episode-begin before it)");
  EXPECT_EQ(stream([](Bytes* s) { add_begin(s, 1, "x"); }),
            "cam.sock: message 0 (episode-begin): episode 1 out of order (expected 0)");
  EXPECT_EQ(stream([](Bytes* s) {
              add_begin(s, 0, "a");
              add_begin(s, 1, "b");
            }),
            "cam.sock: message 1 (episode-begin): episode 1 begins before episode 0 ended");
  EXPECT_EQ(stream([](Bytes* s) {
              add_begin(s, 0, "a");
              add_frame(s, header(0, 0));
              append_episode_end(s, {0, 3, 1});
            }),
            "cam.sock: message 2 (episode-end): episode 0 claims 3 frames rendered and 1 dropped, but 1 arrived");
  EXPECT_EQ(stream([](Bytes* s) {
              add_begin(s, 0, "a");
              append_episode_end(s, {4, 0, 0});
            }),
            "cam.sock: message 1 (episode-end): end of episode 4, which is not the open episode");
  EXPECT_EQ(stream([](Bytes* s) {
              add_begin(s, 0, "a");
              append_end_of_stream(s, {1, 0, 0});
            }),
            "cam.sock: message 1 (end-of-stream): end of stream inside episode 0");
  EXPECT_EQ(stream([](Bytes* s) { append_end_of_stream(s, {2, 0, 0}); }),
            "cam.sock: message 0 (end-of-stream): totals (2 episodes, 0 rendered, 0 dropped) differ from the "
            "stream's (0, 0, 0)");
}

TEST(CameraProtocol, EncoderRefusesWhatTheReaderWould) {
  Bytes s;
  std::string err;
  EXPECT_FALSE(append_episode_begin(&s, {0, std::string(kMaxEpisodeIdBytes + 1, 'x')}, &err));
  EXPECT_NE(err.find("longer than 256"), std::string::npos);
  const Bytes px(1000, 1);
  FrameHeader h = header(0, 0);
  h.width = 0;
  EXPECT_FALSE(append_frame(&s, h, px.data(), 24, {}, &err));
  EXPECT_EQ(err, "width 0 outside [1, 4096]");
  h = header(0, 0);
  EXPECT_FALSE(append_frame(&s, h, px.data(), 10, {}, &err));
  EXPECT_NE(err.find("stride of 10 bytes < 24"), std::string::npos);
  h.gt_reward = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(append_frame(&s, h, px.data(), 24, {}, &err));
  EXPECT_EQ(err, "GT reward is not finite");
  EXPECT_TRUE(s.empty());  // nothing appended by a refusal
}

TEST(CameraProtocol, RandomCorruptionNeverCrashesOrBreaksLimits) {
  const Bytes good = valid_stream();
  Rng rng(2026);
  int refused = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes s = good;
    const int flips = 1 + static_cast<int>(rng.below(4));
    for (int i = 0; i < flips; ++i) s[rng.below(s.size())] ^= static_cast<std::uint8_t>(1 + rng.below(255));
    MemoryByteSource in(s, 1 + rng.below(64));
    CameraStreamReader r(in, "cam.sock");
    Message m;
    ReadResult res;
    while ((res = r.next(&m)) == ReadResult::kMessage)
      if (m.type == MessageType::kFrame) {
        ASSERT_LE(m.frame.width, 4096u);
        ASSERT_EQ(m.pixels.size(), std::size_t{m.frame.width} * m.frame.height * m.frame.channels);
      }
    if (res == ReadResult::kError) {
      ++refused;
      EXPECT_EQ(r.error().rfind("cam.sock: ", 0), 0u);
    }
  }
  // Most flips land in pixel bytes, which the protocol cannot see; the rest must be refused.
  EXPECT_GT(refused, 100);
}

}  // namespace
}  // namespace rapl::camera
