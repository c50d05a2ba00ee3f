// The reward pipeline on synthetic artifacts: init checks, rewards and scaling, resize and
// channel order, streaming end-of-episode rewards vs the offline solve on the same embeddings,
// invalid frames (reported, state unchanged), reset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "firmware/reward/reward_pipeline.h"
#include "shared/ot/sinkhorn.h"
#include "tests/firmware/reward/synthetic_artifact.h"

namespace rapl::reward {
namespace {

using testing::make_synthetic_artifact;
using testing::scene_frame;
using testing::SyntheticSpec;

frames::FrameView view(const std::vector<std::uint8_t>& f, int w, int h, frames::PixelOrder order = frames::PixelOrder::kBgr) {
  return frames::FrameView{f.data(), w, h, 3, static_cast<std::size_t>(w) * 3, order, 1};
}

// An episode of n frames at w x h resembling demo `variant`.
std::vector<std::vector<std::uint8_t>> episode(int n, int w, int h, double variant) {
  std::vector<std::vector<std::uint8_t>> out;
  for (int t = 0; t < n; ++t) out.push_back(scene_frame(w, h, t / double(n - 1), variant));
  return out;
}

RewardPipeline& init_or_die(RewardPipeline& p, const artifact::Artifact& a, PipelineOptions o = {}) {
  std::string err;
  EXPECT_TRUE(p.init(a, o, &err)) << err;
  return p;
}

TEST(RewardPipeline, InitRejectsArtifactsItCannotRun) {
  SyntheticSpec s;
  const artifact::Artifact good = make_synthetic_artifact(s);
  RewardPipeline p;
  std::string err;
  artifact::Artifact a = good;
  a.input.width_px = 40;
  EXPECT_FALSE(p.init(a, {}, &err));
  EXPECT_NE(err.find("does not match the encoder's input tensor"), std::string::npos) << err;
  a = good;
  a.references.dim = 8;
  a.references.values.resize(a.references.scales.size() * 8);
  EXPECT_FALSE(p.init(a, {}, &err));
  EXPECT_NE(err.find("differs from the encoder's output size"), std::string::npos) << err;
  a = good;
  a.ot.cost = 3;
  EXPECT_FALSE(p.init(a, {}, &err));
  a = good;
  std::fill(a.references.values.begin(), a.references.values.begin() + 16, 0);  // a zero reference frame
  EXPECT_FALSE(p.init(a, {}, &err));
  EXPECT_NE(err.find("streaming OT"), std::string::npos) << err;
  EXPECT_FALSE(p.initialized());
  EXPECT_EQ(p.push_frame(view(scene_frame(32, 32, 0, 0), 32, 32)).status, FrameStatus::kNotInitialized);
  EXPECT_TRUE(p.init(good, {}, &err)) << err;
}

TEST(RewardPipeline, RewardsOfAnEpisode) {
  SyntheticSpec s;
  s.reward_scale = 2.5;
  s.reward_offset = 1.0;
  const artifact::Artifact a = make_synthetic_artifact(s);
  RewardPipeline p;
  init_or_die(p, a);
  EXPECT_EQ(p.demo_count(), 3);
  EXPECT_EQ(p.embedding_dim(), 16);
  EXPECT_EQ(p.max_frames(), 40);
  EXPECT_GT(p.allocated_bytes(), p.encoder().arena_bytes());
  const auto frames = episode(20, 64, 48, 0.3);  // resized 64x48 -> 32x32 (area)
  for (int t = 0; t < 20; ++t) {
    const FrameReward r = p.push_frame(view(frames[t], 64, 48));
    ASSERT_EQ(r.status, FrameStatus::kOk) << describe(r.status);
    EXPECT_EQ(r.frame_index, t);
    EXPECT_GE(r.ot_reward, -2.f);
    EXPECT_LE(r.ot_reward, 0.f);
    EXPECT_NEAR(r.reward, 2.5 * r.ot_reward + 1.0, 1e-12);
    EXPECT_GE(r.closest_demo, 0);
    EXPECT_LT(r.closest_demo, 3);
    EXPECT_TRUE(r.converged);
    EXPECT_GE(r.latency.total_us, r.latency.encode_us);
    EXPECT_GT(r.latency.encode_us, 0);
  }
  EXPECT_EQ(p.frame_count(), 20);
  std::vector<double> rewards(20);
  ASSERT_EQ(p.episode_rewards(rewards), FrameStatus::kOk);
  std::vector<float> ot(20);
  ASSERT_EQ(p.episode_ot_rewards(ot), FrameStatus::kOk);
  for (int t = 0; t < 20; ++t) EXPECT_NEAR(rewards[t], 2.5 * ot[t] + 1.0, 1e-12);
  std::vector<double> small(5);
  EXPECT_EQ(p.episode_rewards(small), FrameStatus::kCapacityExceeded);
  // The embeddings discriminate: the frames are not all the same to the encoder.
  double spread = 0;
  for (int j = 0; j < 16; ++j) spread += std::fabs(p.embedding(0)[j] - p.embedding(19)[j]);
  EXPECT_GT(spread, 0.1);
}

// End of episode: streaming (float, warm-started, frame by frame) against the offline solve of the
// same embeddings and references (solve_against_closest_reference), in double and in float.
TEST(RewardPipeline, EndOfEpisodeEqualsOffline) {
  for (double eps : {1.0, 0.1, 0.05}) {
    SyntheticSpec s;
    s.epsilon = eps;
    s.demos = 4;
    s.demo_length = 15;
    s.tolerance = 1e-9;  // raised to 1e-6 for the float stream (PipelineOptions::min_float_tolerance)
    const artifact::Artifact a = make_synthetic_artifact(s);
    RewardPipeline p;
    init_or_die(p, a);
    EXPECT_EQ(p.ot_params().tolerance, 1e-6);
    const int n = 30;
    const auto frames = episode(n, 48, 48, 0.6);
    std::vector<float> streamed_newest;
    for (const auto& f : frames) {
      const FrameReward r = p.push_frame(view(f, 48, 48));
      ASSERT_EQ(r.status, FrameStatus::kOk);
      streamed_newest.push_back(r.ot_reward);
    }
    std::vector<float> ours(n);
    ASSERT_EQ(p.episode_ot_rewards(ours), FrameStatus::kOk);

    ot::Matrix<double> x(n, p.embedding_dim());
    for (int t = 0; t < n; ++t)
      for (int j = 0; j < p.embedding_dim(); ++j) x(t, j) = p.embedding(t)[j];
    std::vector<ot::Matrix<double>> refs;
    for (const auto& m : p.references()) refs.push_back(m.cast<double>());
    ot::SinkhornParams dp;
    dp.epsilon = eps;
    dp.tolerance = 1e-10;
    dp.max_iterations = 100000;
    const auto offline = ot::solve_against_closest_reference<double>(x, refs, dp);
    ASSERT_EQ(offline.status, ot::OtStatus::kOk);
    EXPECT_EQ(offline.reference_index, p.closest_demo()) << "eps " << eps;
    EXPECT_EQ(p.closest_demo(), 2) << "the episode follows demo 2's path";
    double max_diff = 0, max_cost_diff = 0;
    for (int t = 0; t < n; ++t) max_diff = std::max(max_diff, std::fabs(ours[t] - offline.best.row_reward(t)));
    for (int k = 0; k < p.demo_count(); ++k)
      max_cost_diff = std::max(max_cost_diff, std::fabs(p.total_cost(k) - offline.total_costs[k]));
    // The stated tolerance (docs/runtime.md): |reward difference| <= 1e-4, |cost difference| <= 1e-5.
    EXPECT_LE(max_diff, 1e-4) << "eps " << eps;
    EXPECT_LE(max_cost_diff, 1e-5) << "eps " << eps;
    // The newest frame's streamed reward at the last frame is the offline reward of that frame.
    EXPECT_NEAR(streamed_newest.back(), offline.best.row_reward(n - 1), 1e-4);

    // Float offline on the same float embeddings.
    ot::Matrix<float> xf = x.cast<float>();
    ot::SinkhornParams fp = p.ot_params();
    const auto offline_f = ot::solve_against_closest_reference<float>(xf, p.references(), fp);
    ASSERT_EQ(offline_f.status, ot::OtStatus::kOk);
    double max_diff_f = 0;
    for (int t = 0; t < n; ++t) max_diff_f = std::max(max_diff_f, double(std::fabs(ours[t] - offline_f.best.row_reward(t))));
    EXPECT_LE(max_diff_f, 1e-4);
    std::printf("eps %.2f (pipeline %.2f), closest %d, cost %.4f: max |streaming - offline double| reward %.2e, cost %.2e; vs offline float %.2e\n", eps,
                p.ot_params().epsilon, p.closest_demo(), double(p.total_cost(p.closest_demo())), max_diff, max_cost_diff,
                max_diff_f);
  }
}

TEST(RewardPipeline, ChannelOrderAndResize) {
  SyntheticSpec s;
  s.order = artifact::ChannelOrder::kRgb;
  const artifact::Artifact a = make_synthetic_artifact(s);
  RewardPipeline bgr, rgb;
  init_or_die(bgr, a);
  init_or_die(rgb, a);
  const auto f = scene_frame(32, 32, 0.4, 0.3);
  const auto swapped = testing::swap_red_blue(f);
  const FrameReward r1 = bgr.push_frame(view(f, 32, 32, frames::PixelOrder::kBgr));
  const FrameReward r2 = rgb.push_frame(view(swapped, 32, 32, frames::PixelOrder::kRgb));
  ASSERT_EQ(r1.status, FrameStatus::kOk);
  ASSERT_EQ(r2.status, FrameStatus::kOk);
  EXPECT_EQ(r1.ot_reward, r2.ot_reward);
  // The spec is RGB: the preprocessed frame is the RGB image in both cases.
  EXPECT_TRUE(std::equal(bgr.preprocessed().begin(), bgr.preprocessed().end(), swapped.begin()));
  EXPECT_TRUE(std::equal(rgb.preprocessed().begin(), rgb.preprocessed().end(), swapped.begin()));
  // A non-contiguous frame (row stride with padding) at another size gives what the packed one gives.
  const auto big = scene_frame(70, 50, 0.4, 0.3);
  std::vector<std::uint8_t> padded(50 * (70 * 3 + 13), 0);
  for (int y = 0; y < 50; ++y) std::copy(big.begin() + y * 210, big.begin() + (y + 1) * 210, padded.begin() + y * 223);
  RewardPipeline p1, p2;
  init_or_die(p1, a);
  init_or_die(p2, a);
  const FrameReward q1 = p1.push_frame(view(big, 70, 50));
  const FrameReward q2 = p2.push_frame(frames::FrameView{padded.data(), 70, 50, 3, 223, frames::PixelOrder::kBgr, 1});
  ASSERT_EQ(q1.status, FrameStatus::kOk);
  EXPECT_EQ(q1.ot_reward, q2.ot_reward);
  EXPECT_TRUE(std::equal(p1.preprocessed().begin(), p1.preprocessed().end(), p2.preprocessed().begin()));
}

// Invalid frames are reported and change nothing: the pipeline that saw them ends the episode with
// exactly the rewards of one that never did.
TEST(RewardPipeline, InvalidFramesAreReportedAndLeaveTheStateUnchanged) {
  SyntheticSpec s;
  s.max_frames = 12;
  PipelineOptions o;
  o.max_frame_width = 200;
  o.max_frame_height = 200;
  const artifact::Artifact a = make_synthetic_artifact(s);
  RewardPipeline clean, dirty;
  init_or_die(clean, a, o);
  init_or_die(dirty, a, o);
  const auto frames = episode(12, 40, 40, 0.0);
  const std::vector<std::uint8_t> black(40 * 40 * 3, 0), gray(40 * 40 * 3, 128), big(201 * 10 * 3, 9);
  std::vector<std::uint8_t> noisy = frames[0];
  struct Bad {
    frames::FrameView v;
    FrameStatus expected;
  };
  const std::vector<Bad> bad = {
      {frames::FrameView{nullptr, 40, 40, 3, 120, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadFrame},
      {frames::FrameView{frames[0].data(), 0, 40, 3, 120, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadFrame},
      {frames::FrameView{frames[0].data(), 40, 0, 3, 120, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadFrame},
      {frames::FrameView{frames[0].data(), 40, 40, 3, 100, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadFrame},
      {frames::FrameView{frames[0].data(), 20, 40, 3, 240, frames::PixelOrder::kBgr, 2}, FrameStatus::kBadPixelType},
      {frames::FrameView{frames[0].data(), 40, 40, 1, 40, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadChannelCount},
      {frames::FrameView{frames[0].data(), 30, 40, 4, 120, frames::PixelOrder::kBgr, 1}, FrameStatus::kBadChannelCount},
      {frames::FrameView{big.data(), 201, 10, 3, 603, frames::PixelOrder::kBgr, 1}, FrameStatus::kFrameTooLarge},
      {view(black, 40, 40), FrameStatus::kConstantFrame},
      {view(gray, 40, 40), FrameStatus::kConstantFrame},
  };
  std::int64_t expected_rejected = 0;
  for (int t = 0; t < 12; ++t) {
    const FrameReward good = clean.push_frame(view(frames[t], 40, 40));
    ASSERT_EQ(good.status, FrameStatus::kOk);
    const int count_before = dirty.frame_count();
    const int closest_before = dirty.closest_demo();
    const Bad& b = bad[t % bad.size()];
    const FrameReward r = dirty.push_frame(b.v);
    EXPECT_EQ(r.status, b.expected) << "case " << t % bad.size() << ": got " << to_string(r.status);
    EXPECT_EQ(r.frame_index, -1);
    EXPECT_EQ(r.closest_demo, -1);
    EXPECT_EQ(r.reward, 0.0);
    EXPECT_EQ(dirty.frame_count(), count_before);
    EXPECT_EQ(dirty.closest_demo(), closest_before);
    EXPECT_EQ(dirty.rejected_frames(), ++expected_rejected);
    const FrameReward ok = dirty.push_frame(view(frames[t], 40, 40));
    ASSERT_EQ(ok.status, FrameStatus::kOk);
    EXPECT_EQ(ok.frame_index, good.frame_index);
    EXPECT_EQ(ok.ot_reward, good.ot_reward);
    EXPECT_EQ(ok.closest_demo, good.closest_demo);
  }
  // The episode is full: one more frame is refused as over capacity.
  const FrameReward over = dirty.push_frame(view(frames[0], 40, 40));
  EXPECT_EQ(over.status, FrameStatus::kCapacityExceeded);
  EXPECT_NE(std::string(describe(over.status)).find("max_frames"), std::string::npos);
  std::vector<float> r1(12), r2(12);
  ASSERT_EQ(clean.episode_ot_rewards(r1), FrameStatus::kOk);
  ASSERT_EQ(dirty.episode_ot_rewards(r2), FrameStatus::kOk);
  EXPECT_EQ(r1, r2);
  // Every status has a name and a reason.
  for (int i = 0; i <= static_cast<int>(FrameStatus::kOtFailure); ++i) {
    EXPECT_STRNE(to_string(static_cast<FrameStatus>(i)), "unknown");
    EXPECT_STRNE(describe(static_cast<FrameStatus>(i)), "unknown status");
  }
}

// Encoders whose output is NaN/inf or the zero vector: the frame is refused, never published.
TEST(RewardPipeline, DegenerateAndNonFiniteEmbeddings) {
  SyntheticSpec s;
  artifact::Artifact a = make_synthetic_artifact(s);
  const auto f = scene_frame(32, 32, 0.5, 0.1);
  {
    // Output scale near FLT_MAX: dequantized values overflow to infinity.
    // The head's weight scales grow by the same factor, so its requantization is unchanged.
    artifact::Artifact inf = a;
    const artifact::OpRecord& fc = inf.graph.ops.back();
    const std::uint32_t cout = inf.graph.tensors[fc.output].dims[3];
    float& out_scale = inf.graph.tensors[inf.graph.output_tensor].scale;
    const double k = 3e38 / out_scale;
    out_scale = 3e38f;
    for (std::uint32_t c = 0; c < cout; ++c) {
      float w;
      std::memcpy(&w, inf.graph.weights.data() + fc.weight_scales_offset + 4 * c, 4);
      w = static_cast<float>(w * k);
      std::memcpy(inf.graph.weights.data() + fc.weight_scales_offset + 4 * c, &w, 4);
    }
    RewardPipeline p;
    init_or_die(p, inf);
    const FrameReward r = p.push_frame(view(f, 32, 32));
    EXPECT_EQ(r.status, FrameStatus::kNonFiniteEmbedding) << to_string(r.status);
    EXPECT_EQ(p.frame_count(), 0);
  }
  {
    // Head with zero weights and bias: every output equals the zero point (the zero vector).
    artifact::Artifact zero = a;
    const artifact::OpRecord& fc = zero.graph.ops.back();
    ASSERT_EQ(fc.type, static_cast<std::uint32_t>(artifact::OpType::kFullyConnected));
    const std::uint32_t cout = zero.graph.tensors[fc.output].dims[3];
    const std::uint32_t cin = static_cast<std::uint32_t>(artifact::element_count(zero.graph.tensors[fc.input0]));
    std::fill_n(zero.graph.weights.begin() + fc.weights_offset, cout * cin, 0);
    std::fill_n(zero.graph.weights.begin() + fc.bias_offset, cout * 4, 0);
    RewardPipeline p;
    init_or_die(p, zero);
    const FrameReward r = p.push_frame(view(f, 32, 32));
    EXPECT_EQ(r.status, FrameStatus::kDegenerateEmbedding) << to_string(r.status);
    EXPECT_EQ(p.frame_count(), 0);
    EXPECT_EQ(p.closest_demo(), -1);
  }
}

TEST(RewardPipeline, ResetStartsAnIdenticalEpisode) {
  const artifact::Artifact a = make_synthetic_artifact(SyntheticSpec{});
  RewardPipeline p;
  init_or_die(p, a);
  const auto frames = episode(15, 32, 32, 0.3);
  std::vector<float> first, second;
  for (const auto& f : frames) first.push_back(p.push_frame(view(f, 32, 32)).ot_reward);
  p.reset();
  EXPECT_EQ(p.frame_count(), 0);
  EXPECT_EQ(p.closest_demo(), -1);
  for (const auto& f : frames) second.push_back(p.push_frame(view(f, 32, 32)).ot_reward);
  EXPECT_EQ(first, second);
}

}  // namespace
}  // namespace rapl::reward
