#pragma once
/// @file
/// The camera's outgoing queue between the simulation thread (which renders and encodes frames)
/// and the sender thread (which writes them to the reader's socket). It holds at most `capacity`
/// frames, so a slow or stalled reader cannot make the camera's memory grow:
///
/// - SlowReaderPolicy::kDrop (a real camera): push never waits; when the queue is full the oldest
///   queued frame is dropped (its buffer reused). Episode and end-of-stream messages are never
///   dropped.
/// - SlowReaderPolicy::kBlock: push waits until the sender has taken a frame, so the simulation
///   runs at the reader's pace and nothing is lost.
///
/// Frame buffers are recycled through a pool: at most capacity + 2 exist (queued, one being
/// filled, one being sent), whatever the reader does.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "shared/camera/wire_format.h"

namespace rapl::hil_camera {

enum class SlowReaderPolicy { kDrop, kBlock };

/// One queued item: an encoded frame message, or a control message the sender encodes when it
/// sends it (episode-end and end-of-stream carry counts only known then).
struct QueueItem {
  camera::MessageType type = camera::MessageType::kFrame;
  std::vector<std::uint8_t> frame_bytes;  ///< kFrame: the encoded message
  std::uint64_t episode = 0;              ///< the episode the item belongs to (or the count, end-of-stream)
  std::string episode_id;                 ///< kEpisodeBegin
  std::uint64_t frames_rendered = 0;      ///< kEpisodeEnd: the episode's; kEndOfStream: the stream's
};

struct QueueStats {
  std::int64_t frames_pushed = 0;
  std::int64_t frames_dropped = 0;
  std::size_t max_queued_frames = 0;
  std::size_t max_queued_bytes = 0;     ///< frame bytes queued at once, at most
  std::size_t buffers_allocated = 0;    ///< frame buffers ever created
};

class SendQueue {
 public:
  SendQueue(std::size_t capacity_frames, SlowReaderPolicy policy);

  /// An empty frame buffer to encode into (recycled when one is free).
  std::vector<std::uint8_t> take_buffer();
  /// Queues an encoded frame. @return false when the queue was aborted (the sender failed).
  bool push_frame(std::vector<std::uint8_t>&& bytes);
  /// Queues a control message (never dropped). @return false when aborted.
  bool push_control(QueueItem item);
  /// Sender side: waits for the next item. @return false when finished and drained, or aborted.
  bool pop(QueueItem* out);
  /// Sender side: returns a sent frame's buffer to the pool.
  void give_back(std::vector<std::uint8_t>&& buffer);
  /// No more items; pop() drains what is queued, then returns false.
  void finish();
  /// The sender failed: wakes a producer blocked in push, makes every push fail.
  void abort();

  QueueStats stats() const;

 private:
  void drop_oldest_frame_locked();

  const std::size_t capacity_;
  const SlowReaderPolicy policy_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<QueueItem> items_;
  std::size_t frames_ = 0, bytes_ = 0;  // queued frame count and bytes
  std::vector<std::vector<std::uint8_t>> pool_;
  bool finished_ = false, aborted_ = false;
  QueueStats stats_;
};

}  // namespace rapl::hil_camera
