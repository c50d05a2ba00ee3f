// Once every buffer has held a frame of the current size, HilFrameStream::push and next allocate
// nothing (fixed ring, slot buffers reused, buffers swapped with the consumer).
#include <gtest/gtest.h>

#include "firmware/frames/hil_frame_stream.h"
#include "tests/support/allocation_guard.h"

namespace rapl::frames {
namespace {

TEST(HilStreamAllocation, SteadyStateAllocatesNothing) {
  HilFrameStream stream({3, 100});
  cv::Mat image(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  CapturedFrame f;
  for (int i = 0; i < 10; ++i) {  // warm up: every slot and the consumer's buffer get a 64x48 image
    stream.push(image, i);
    stream.push(image, i);
    ASSERT_EQ(stream.next(&f), SourceStatus::kOk);
  }
  long allocations = 0;
  {
    testing_support::AllocationGuard guard;
    for (int i = 0; i < 200; ++i) {
      stream.push(image, i);
      stream.push(image, i);  // the queue fills up: drop-oldest also reuses buffers
      stream.next(&f);
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(stream.dropped(), 0);
}

}  // namespace
}  // namespace rapl::frames
