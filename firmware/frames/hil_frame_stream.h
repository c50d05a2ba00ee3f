#pragma once
/// @file
/// The HIL camera: an in-process, thread-safe, bounded queue that a simulator (hil/sim renders)
/// pushes frames into and the reward runtime reads as a FrameSource. Like a real camera it never
/// blocks the producer: when the queue is full the oldest frame is dropped (dropped() counts
/// them). close() ends the stream; next() then drains what is queued and reports kEndOfStream.
///
/// Usage:
///   rapl::frames::HilFrameStream stream({.capacity = 4, .timeout_ms = 1000});
///   // simulator thread:
///   stream.push(render(snapshot), sim_time_s);   // copies the pixels
///   stream.close();
///   // runtime thread: use it as any FrameSource (stream.next(&frame)).
///
/// The queue's slots keep their pixel buffers and next() swaps buffers with the caller's
/// CapturedFrame, so once every buffer has held a frame of the current size, push() and next()
/// allocate nothing. As with cv::VideoCapture::read, a frame's buffer is recycled: clone() the
/// image to keep it beyond the next call.
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "firmware/frames/frame_source.h"

namespace rapl::frames {

/// What a producer may attach to a frame (CapturedFrame's fields of the same names).
struct FrameTags {
  std::int64_t index = -1;    ///< < 0: the stream numbers frames itself (0, 1, ... in push order)
  std::int64_t episode = -1;  ///< episode number, -1 for none
  double gt_reward = std::numeric_limits<double>::quiet_NaN();  ///< evaluation side channel
};

struct HilStreamOptions {
  std::size_t capacity = 4;  ///< frames held at most (>= 1)
  int timeout_ms = 1000;     ///< next() waits this long for a frame, then returns kTimeout (< 0: forever)
};

class HilFrameStream : public FrameSource {
 public:
  explicit HilFrameStream(const HilStreamOptions& options = {});

  enum class PushResult {
    kQueued,         ///< the frame is queued
    kDroppedOldest,  ///< queued; the oldest queued frame was dropped to make room
    kClosed,         ///< the stream is closed; the frame was discarded
    kBadFrame,       ///< empty image or not 8-bit; discarded
  };
  /// Producer side (any thread): copies `image` (8-bit, 1 or 3 channels, BGR) into the queue.
  PushResult push(const cv::Mat& image, double timestamp_s, const FrameTags& tags = {});
  /// Ends the stream (any thread); wakes a waiting next().
  void close();

  SourceStatus next(CapturedFrame* out) override;
  const std::string& error() const override { return error_; }
  std::string describe() const override;

  std::int64_t pushed() const;
  std::int64_t dropped() const;

 private:
  struct Slot {
    cv::Mat image;
    double timestamp_s = 0;
    std::int64_t index = 0;
    FrameTags tags;
  };
  HilStreamOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  // Queued slot indices, oldest first: a fixed ring (a std::deque would allocate as it moves).
  std::vector<std::size_t> ring_;      // capacity
  std::size_t head_ = 0, count_ = 0;
  std::vector<std::size_t> free_;      // slots not queued (capacity reserved at construction)
  std::vector<Slot> slots_;            // capacity
  bool closed_ = false;
  std::int64_t pushed_ = 0, dropped_ = 0;
  std::string error_;
};

}  // namespace rapl::frames
