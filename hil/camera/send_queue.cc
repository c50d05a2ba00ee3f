#include "hil/camera/send_queue.h"

#include <algorithm>

namespace rapl::hil_camera {

SendQueue::SendQueue(std::size_t capacity_frames, SlowReaderPolicy policy)
    : capacity_(std::max<std::size_t>(capacity_frames, 1)), policy_(policy) {}

std::vector<std::uint8_t> SendQueue::take_buffer() {
  std::lock_guard lock(mutex_);
  if (pool_.empty()) {
    ++stats_.buffers_allocated;
    return {};
  }
  std::vector<std::uint8_t> b = std::move(pool_.back());
  pool_.pop_back();
  b.clear();  // keeps the capacity: encoding the next frame of the same size allocates nothing
  return b;
}

void SendQueue::give_back(std::vector<std::uint8_t>&& buffer) {
  std::lock_guard lock(mutex_);
  pool_.push_back(std::move(buffer));
}

void SendQueue::drop_oldest_frame_locked() {
  auto it = std::find_if(items_.begin(), items_.end(),
                         [](const QueueItem& i) { return i.type == camera::MessageType::kFrame; });
  bytes_ -= it->frame_bytes.size();
  pool_.push_back(std::move(it->frame_bytes));
  items_.erase(it);
  --frames_;
  ++stats_.frames_dropped;
}

bool SendQueue::push_frame(std::vector<std::uint8_t>&& bytes) {
  std::unique_lock lock(mutex_);
  if (policy_ == SlowReaderPolicy::kBlock) changed_.wait(lock, [&] { return aborted_ || frames_ < capacity_; });
  if (aborted_) return false;
  if (frames_ >= capacity_) drop_oldest_frame_locked();  // kDrop: a camera does not wait
  bytes_ += bytes.size();
  ++frames_;
  ++stats_.frames_pushed;
  QueueItem item;
  item.type = camera::MessageType::kFrame;
  item.frame_bytes = std::move(bytes);
  items_.push_back(std::move(item));
  stats_.max_queued_frames = std::max(stats_.max_queued_frames, frames_);
  stats_.max_queued_bytes = std::max(stats_.max_queued_bytes, bytes_);
  lock.unlock();
  changed_.notify_all();
  return true;
}

bool SendQueue::push_control(QueueItem item) {
  {
    std::lock_guard lock(mutex_);
    if (aborted_) return false;
    items_.push_back(std::move(item));
  }
  changed_.notify_all();
  return true;
}

bool SendQueue::pop(QueueItem* out) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return aborted_ || finished_ || !items_.empty(); });
  if (aborted_ || items_.empty()) return false;
  *out = std::move(items_.front());
  items_.pop_front();
  if (out->type == camera::MessageType::kFrame) {
    --frames_;
    bytes_ -= out->frame_bytes.size();
  }
  lock.unlock();
  changed_.notify_all();  // a producer blocked on a full queue may go on
  return true;
}

void SendQueue::finish() {
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  changed_.notify_all();
}

void SendQueue::abort() {
  {
    std::lock_guard lock(mutex_);
    aborted_ = true;
  }
  changed_.notify_all();
}

QueueStats SendQueue::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace rapl::hil_camera
