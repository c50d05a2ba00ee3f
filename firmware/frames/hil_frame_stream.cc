#include "firmware/frames/hil_frame_stream.h"

#include <chrono>

namespace rapl::frames {

HilFrameStream::HilFrameStream(const HilStreamOptions& options) : options_(options) {
  if (options_.capacity < 1) options_.capacity = 1;
  slots_.resize(options_.capacity);
  ring_.assign(options_.capacity, 0);
  free_.reserve(options_.capacity);
  for (std::size_t i = 0; i < slots_.size(); ++i) free_.push_back(i);
}

HilFrameStream::PushResult HilFrameStream::push(const cv::Mat& image, double timestamp_s, const FrameTags& tags) {
  if (image.empty() || image.depth() != CV_8U) return PushResult::kBadFrame;
  std::unique_lock lock(mutex_);
  if (closed_) return PushResult::kClosed;
  PushResult result = PushResult::kQueued;
  std::size_t slot;
  if (count_ >= options_.capacity) {
    slot = ring_[head_];  // a camera drops the oldest frame when the reader is late
    head_ = (head_ + 1) % options_.capacity;
    --count_;
    ++dropped_;
    result = PushResult::kDroppedOldest;
  } else {
    slot = free_.back();
    free_.pop_back();
  }
  image.copyTo(slots_[slot].image);  // reuses the slot's buffer when the size is unchanged
  slots_[slot].timestamp_s = timestamp_s;
  slots_[slot].index = tags.index >= 0 ? tags.index : pushed_;
  slots_[slot].tags = tags;
  ++pushed_;
  ring_[(head_ + count_) % options_.capacity] = slot;
  ++count_;
  lock.unlock();
  ready_.notify_one();
  return result;
}

void HilFrameStream::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

SourceStatus HilFrameStream::next(CapturedFrame* out) {
  std::unique_lock lock(mutex_);
  auto has_work = [&] { return count_ > 0 || closed_; };
  if (options_.timeout_ms < 0) {
    ready_.wait(lock, has_work);
  } else if (!ready_.wait_for(lock, std::chrono::milliseconds(options_.timeout_ms), has_work)) {
    return SourceStatus::kTimeout;
  }
  if (count_ == 0) return SourceStatus::kEndOfStream;
  const std::size_t slot = ring_[head_];
  head_ = (head_ + 1) % options_.capacity;
  --count_;
  // Swap buffers instead of copying: the consumer's previous buffer goes back to the slot.
  cv::swap(out->image, slots_[slot].image);
  out->index = slots_[slot].index;
  out->timestamp_s = slots_[slot].timestamp_s;
  out->episode = slots_[slot].tags.episode;
  out->gt_reward = slots_[slot].tags.gt_reward;
  free_.push_back(slot);
  return SourceStatus::kOk;
}

std::string HilFrameStream::describe() const {
  std::lock_guard lock(mutex_);
  return "HIL stream (capacity " + std::to_string(options_.capacity) + ", " + std::to_string(pushed_) +
         " pushed, " + std::to_string(dropped_) + " dropped)";
}

std::int64_t HilFrameStream::pushed() const {
  std::lock_guard lock(mutex_);
  return pushed_;
}

std::int64_t HilFrameStream::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace rapl::frames
