// The whole per-frame path allocates nothing: checks, resize (both methods, frames of changing
// sizes, so the resize tables are rebuilt), channel reorder, pixel table, int8 encoder (every
// ISA), embedding checks, streaming OT, refused frames, reset and the end-of-episode rewards.
// The counting allocator comes from tests/support/allocation_guard.h.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/reward/reward_pipeline.h"
#include "tests/firmware/reward/synthetic_artifact.h"
#include "tests/support/allocation_guard.h"

namespace rapl::reward {
namespace {

using testing_support::AllocationGuard;

TEST(RewardAllocation, TheGuardSeesAllocations) {
  AllocationGuard guard;
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(guard.count(), 2);
}

TEST(RewardAllocation, PerFramePathAllocatesNothing) {
  for (auto method : {artifact::ResizeMethod::kArea, artifact::ResizeMethod::kBilinear}) {
    testing::SyntheticSpec s;
    s.resize = method;
    s.max_frames = 16;
    const artifact::Artifact a = testing::make_synthetic_artifact(s);
    for (nn::Isa isa : nn::available_isas()) {
      RewardPipeline p;
      PipelineOptions o;
      o.isa = isa;
      std::string err;
      ASSERT_TRUE(p.init(a, o, &err)) << err;  // init allocates
      // Frames made before the guard: several sizes (shrink, enlarge, same size), a constant one.
      const int sizes[][2] = {{64, 48}, {32, 32}, {20, 24}, {100, 75}, {33, 31}};
      std::vector<std::vector<std::uint8_t>> frames;
      for (const auto& sz : sizes) frames.push_back(testing::scene_frame(sz[0], sz[1], 0.3, 0.2));
      const std::vector<std::uint8_t> black(32 * 32 * 3, 0);
      std::vector<double> rewards(16);
      long allocations = 0;
      int accepted = 0;
      {
        AllocationGuard guard;
        for (int episode = 0; episode < 2; ++episode) {
          p.reset();
          for (int t = 0; t < 18; ++t) {  // 16 accepted, then over capacity
            const auto& sz = sizes[t % 5];
            const auto& f = frames[t % 5];
            const FrameReward r = p.push_frame(
                frames::FrameView{f.data(), sz[0], sz[1], 3, static_cast<std::size_t>(sz[0]) * 3,
                                  t % 2 ? frames::PixelOrder::kRgb : frames::PixelOrder::kBgr, 1});
            accepted += r.status == FrameStatus::kOk;
            p.push_frame(frames::FrameView{black.data(), 32, 32, 3, 96, frames::PixelOrder::kBgr, 1});  // refused
          }
          p.episode_rewards(rewards);
        }
        allocations = guard.count();
      }
      EXPECT_EQ(accepted, 32);
      EXPECT_EQ(allocations, 0) << nn::to_string(isa) << (method == artifact::ResizeMethod::kArea ? " area" : " bilinear");
    }
  }
}

}  // namespace
}  // namespace rapl::reward
