#pragma once
/// @file
/// A V4L2 camera (/dev/videoN) through cv::VideoCapture with the CAP_V4L2 backend. Frames are
/// BGR 8-bit as OpenCV converts them; timestamps are seconds of CLOCK_MONOTONIC since the first
/// frame. A read that fails (unplugged camera, driver error) is kError naming the device and frame.
#include <memory>
#include <string>

#include "firmware/frames/frame_source.h"

namespace rapl::frames {

struct CameraOptions {
  int width_px = 0;    ///< requested capture size; 0 keeps the driver's default
  int height_px = 0;
  double fps = 0;      ///< requested frame rate; 0 keeps the default
};

/// Opens `device` (e.g. "/dev/video0"). @return nullptr with *error set: "/dev/video0: no such
/// device", "...: not a character device", or "...: cannot open with OpenCV's V4L2 backend ...".
std::unique_ptr<FrameSource> open_v4l2_camera(const std::string& device, const CameraOptions& options,
                                              std::string* error);

}  // namespace rapl::frames
