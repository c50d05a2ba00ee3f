// The camera's outgoing queue (hil/camera/send_queue.h): bounded for a reader that does not read,
// drop-oldest or blocking, control messages never dropped, buffers recycled.
#include <gtest/gtest.h>

#include <thread>

#include "hil/camera/send_queue.h"

namespace rapl::hil_camera {
namespace {

std::vector<std::uint8_t> frame_bytes(SendQueue& q, std::uint8_t tag) {
  std::vector<std::uint8_t> b = q.take_buffer();
  b.assign(1000, tag);
  return b;
}

QueueItem control(camera::MessageType type, std::uint64_t episode) {
  QueueItem i;
  i.type = type;
  i.episode = episode;
  return i;
}

TEST(SendQueue, DropPolicyKeepsTheNewestFramesAndEveryControlMessage) {
  SendQueue q(3, SlowReaderPolicy::kDrop);
  ASSERT_TRUE(q.push_control(control(camera::MessageType::kEpisodeBegin, 0)));
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(q.push_frame(frame_bytes(q, static_cast<std::uint8_t>(i))));
  ASSERT_TRUE(q.push_control(control(camera::MessageType::kEpisodeEnd, 0)));
  q.finish();
  const QueueStats s = q.stats();
  EXPECT_EQ(s.frames_pushed, 100);
  EXPECT_EQ(s.frames_dropped, 97);
  EXPECT_EQ(s.max_queued_frames, 3u);
  EXPECT_EQ(s.max_queued_bytes, 3000u);
  EXPECT_LE(s.buffers_allocated, 4u) << "dropped frames' buffers are reused";
  std::vector<int> order;
  QueueItem item;
  while (q.pop(&item))
    order.push_back(item.type == camera::MessageType::kFrame ? item.frame_bytes[0] : -static_cast<int>(item.type));
  EXPECT_EQ(order, (std::vector<int>{-1, 97, 98, 99, -3}));
}

TEST(SendQueue, BlockPolicyWaitsForTheReaderAndLosesNothing) {
  SendQueue q(2, SlowReaderPolicy::kBlock);
  std::thread producer([&] {
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(q.push_frame(frame_bytes(q, static_cast<std::uint8_t>(i))));
    q.finish();
  });
  std::vector<int> got;
  QueueItem item;
  while (q.pop(&item)) {
    got.push_back(item.frame_bytes[0]);
    q.give_back(std::move(item.frame_bytes));
  }
  producer.join();
  ASSERT_EQ(got.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(got[i], i);
  EXPECT_EQ(q.stats().frames_dropped, 0);
  EXPECT_LE(q.stats().max_queued_frames, 2u);
  EXPECT_LE(q.stats().buffers_allocated, 4u);
}

TEST(SendQueue, AbortReleasesABlockedProducer) {
  SendQueue q(1, SlowReaderPolicy::kBlock);
  ASSERT_TRUE(q.push_frame(frame_bytes(q, 0)));
  bool second = true;
  std::thread producer([&] { second = q.push_frame(frame_bytes(q, 1)); });  // blocks: queue full
  q.abort();                                                                // the sender failed
  producer.join();
  EXPECT_FALSE(second);
  EXPECT_FALSE(q.push_control(control(camera::MessageType::kEndOfStream, 1)));
  QueueItem item;
  EXPECT_FALSE(q.pop(&item));
}

}  // namespace
}  // namespace rapl::hil_camera
