#pragma once
/// @file
/// The one interface between the reward runtime and wherever its images come from. Backends:
/// a video file (video_file_source.h), a folder of images (image_folder_source.h), a V4L2 camera
/// through OpenCV (v4l2_camera_source.h), an in-process HIL stream a simulator pushes rendered
/// frames into (hil_frame_stream.h) and the HIL camera's socket (socket_camera_source.h), which
/// feeds such a stream from rapl-hil-camera. Every backend yields 8-bit images (BGR for colour,
/// as OpenCV decodes them).
///
/// Usage:
///   std::string err;
///   std::unique_ptr<rapl::frames::FrameSource> src = rapl::frames::open_video_file("ep.avi", &err);
///   if (!src) { log(err); return; }
///   rapl::frames::CapturedFrame f;
///   rapl::frames::SourceStatus s;
///   while ((s = src->next(&f)) == rapl::frames::SourceStatus::kOk) use(f.view(), f.index);
///   if (s == rapl::frames::SourceStatus::kError) log(src->error());   // names file and frame
///
/// Thread safety: one thread calls next() on a given source (HilFrameStream::push may be called
/// from other threads).
#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "firmware/frames/frame_view.h"

namespace rapl::frames {

/// What next() reports.
enum class SourceStatus {
  kOk,           ///< *out holds a new frame
  kEndOfStream,  ///< no more frames (end of file, last image, HIL stream closed and drained)
  kTimeout,      ///< no frame arrived in time (live sources); try again
  kError,        ///< a frame could not be read: error() names the file/device and the frame
};
const char* to_string(SourceStatus s);

/// One image as a source delivers it.
struct CapturedFrame {
  cv::Mat image;              ///< 8-bit, 1 or 3 channels (BGR), continuous or not; reused between calls
  std::int64_t index = -1;    ///< 0-based position in the stream
  double timestamp_s = -1.0;  ///< seconds since the stream's start (video: index / fps); < 0 if unknown
  /// Episode number (0, 1, ...) for sources that carry episodes (the HIL camera,
  /// socket_camera_source.h): a change of it is an episode boundary. -1 for the others (one
  /// source = one episode).
  std::int64_t episode = -1;
  /// Ground-truth reward a simulator sent with the frame (evaluation only, never a pipeline
  /// input); NaN when the source has none.
  double gt_reward = std::numeric_limits<double>::quiet_NaN();
  /// A view of `image` (valid while `image` is unchanged); PixelOrder::kBgr.
  FrameView view() const;
};

/// A stream of frames.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Next frame into *out (its image buffer is reused when the size does not change).
  virtual SourceStatus next(CapturedFrame* out) = 0;
  /// Message of the last kError, naming the file or device and the frame; empty otherwise.
  virtual const std::string& error() const = 0;
  /// One line saying what this source reads, e.g. "video ep.avi (50 frames, 8 fps, 112x112)".
  virtual std::string describe() const = 0;
};

/// A view of any 8-bit (or other depth: element_bytes says) cv::Mat, PixelOrder::kBgr.
FrameView view_of(const cv::Mat& image);

}  // namespace rapl::frames
