#pragma once
/// @file
/// Writes the camera protocol (wire_format.h): each function appends one stream header or message
/// to a byte buffer, so a camera can reuse one buffer per message (clear() keeps its capacity and
/// the steady state allocates nothing).
///
/// Usage:
///   std::vector<std::uint8_t> buf;
///   rapl::camera::append_stream_header(&buf);
///   rapl::camera::append_episode_begin(&buf, {.episode = 0, .id = "ep-0000 skirt"});
///   std::string err;
///   if (!rapl::camera::append_frame(&buf, header, pixels, stride_bytes, {}, &err)) fail(err);
///   send(buf);
#include <cstdint>
#include <string>
#include <vector>

#include "shared/camera/wire_format.h"

namespace rapl::camera {

void append_stream_header(std::vector<std::uint8_t>* out, std::uint16_t major = kMajorVersion,
                          std::uint16_t minor = kMinorVersion);
/// @return false (nothing appended) when the id is longer than kMaxEpisodeIdBytes.
bool append_episode_begin(std::vector<std::uint8_t>* out, const EpisodeBegin& m, std::string* error);
/// Appends a frame whose pixels are rows of `stride_bytes` (>= width * channels) at `pixels`.
/// @return false (nothing appended) when the header breaks the limits or the protocol's rules
/// (size, channels, pixel order, a non-finite timestamp or GT reward); *error says which.
bool append_frame(std::vector<std::uint8_t>* out, const FrameHeader& h, const std::uint8_t* pixels,
                  std::size_t stride_bytes, const Limits& limits, std::string* error);
void append_episode_end(std::vector<std::uint8_t>* out, const EpisodeEnd& m);
void append_end_of_stream(std::vector<std::uint8_t>* out, const EndOfStream& m);

/// The first rule of the protocol a frame header breaks, or empty: shared by encoder and reader.
std::string check_frame_header(const FrameHeader& h, const Limits& limits);

}  // namespace rapl::camera
