#pragma once
/// @file
/// Frames of a video file through cv::VideoCapture with the FFmpeg backend: the project's
/// datasets store every episode as a lossless FFV1 `.avi` (docs/formats.md); imported real data
/// may be `.mp4` (H.264, mp4v) or MJPG. Timestamps are index / fps when the container has a frame
/// rate, else the decoder's position.
#include <memory>
#include <string>

#include "firmware/frames/frame_source.h"

namespace rapl::frames {

/// Opens `path`. @return nullptr with *error set ("ep.avi: no such file", "...: cannot decode
/// video (corrupt or unsupported codec)") if it cannot be read.
std::unique_ptr<FrameSource> open_video_file(const std::string& path, std::string* error);

}  // namespace rapl::frames
