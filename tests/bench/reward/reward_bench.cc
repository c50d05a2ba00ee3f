// Per-frame reward at the default backbone's size, one thread: preprocess + int8 encoder +
// streaming OT against 10 demos x 50 frames x 32-d (tests/firmware/reward/synthetic_artifact.h:
// small-resnet @112 with random int8 weights and a 128 -> 32 head; epsilon 0.1, tolerance 1e-6),
// episodes of 50 frames (max_frames 64). Budget (ARCHITECTURE.md §7): encode + streaming OT
// <= 1 ms p99 per frame. Run:
//   build/<dir>/bench/reward_pipeline_bench --benchmark_repetitions=3
// Counters (microseconds over every timed frame): <stage>_p50/p90/p99/max for preprocess, encode,
// ot and total (wall time), cpu (thread CPU time of the whole call); iterations_max (Sinkhorn iterations of the slowest frame).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <string>
#include <vector>

#include "firmware/reward/reward_pipeline.h"
#include "tests/firmware/reward/synthetic_artifact.h"

namespace {

using rapl::reward::testing::scene_frame;

const rapl::artifact::Artifact& default_artifact() {
  static const rapl::artifact::Artifact a =
      rapl::reward::testing::make_synthetic_artifact(rapl::reward::testing::default_backbone_spec());
  return a;
}

// CPU time of this thread: unlike wall time it excludes preemption by other processes, which on
// a shared machine dominates the wall-time tail.
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

// frame_w x frame_h: 112x112 is the dataset's size (resize is a copy); 640x480 a camera's.
void per_frame_reward(benchmark::State& state, rapl::nn::Isa isa, int frame_w, int frame_h) {
  rapl::reward::RewardPipeline p;
  rapl::reward::PipelineOptions o;
  o.isa = isa;
  std::string err;
  if (!p.init(default_artifact(), o, &err)) {
    state.SkipWithError(err.c_str());
    return;
  }
  // One episode of 50 frames along a path between two demos' paths.
  constexpr int kEpisode = 50;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int t = 0; t < kEpisode; ++t) frames.push_back(scene_frame(frame_w, frame_h, t / double(kEpisode - 1), 0.45));
  std::vector<double> pre, enc, ot, total, cpu;
  int iterations_max = 0, t = 0;
  long refused = 0;
  for (auto _ : state) {
    if (t == kEpisode) {
      p.reset();
      t = 0;
    }
    const auto& f = frames[t++];
    const double c0 = thread_cpu_us();
    const rapl::reward::FrameReward r = p.push_frame(
        rapl::frames::FrameView{f.data(), frame_w, frame_h, 3, static_cast<std::size_t>(frame_w) * 3,
                                rapl::frames::PixelOrder::kBgr, 1});
    const double c1 = thread_cpu_us();
    benchmark::DoNotOptimize(r.reward);
    if (r.status != rapl::reward::FrameStatus::kOk) {
      ++refused;
      continue;
    }
    pre.push_back(r.latency.preprocess_us);
    enc.push_back(r.latency.encode_us);
    ot.push_back(r.latency.ot_us);
    total.push_back(r.latency.total_us);
    cpu.push_back(c1 - c0);
    iterations_max = std::max(iterations_max, r.iterations);
  }
  if (refused > 0) state.SkipWithError("frames were refused");
  const std::pair<const char*, std::vector<double>*> stages[] = {{"pre", &pre}, {"enc", &enc}, {"ot", &ot}, {"total", &total}, {"cpu", &cpu}};
  for (const auto& [name, v] : stages) {
    state.counters[std::string(name) + "_p50"] = pct(*v, 0.5);
    state.counters[std::string(name) + "_p90"] = pct(*v, 0.9);
    state.counters[std::string(name) + "_p99"] = pct(*v, 0.99);
    state.counters[std::string(name) + "_max"] = pct(*v, 1.0);
  }
  state.counters["iterations_max"] = iterations_max;
  state.counters["init_MiB"] = double(p.allocated_bytes()) / (1 << 20);
}

void register_all() {
  for (rapl::nn::Isa isa : rapl::nn::available_isas()) {
    if (isa == rapl::nn::Isa::kReference) continue;  // 8 ms a frame: docs/int8.md
    const std::string name = rapl::nn::to_string(isa);
    benchmark::RegisterBenchmark(("reward_frame_112/" + name).c_str(), [isa](benchmark::State& s) {
      per_frame_reward(s, isa, 112, 112);
    })->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(5000);
    benchmark::RegisterBenchmark(("reward_frame_640x480/" + name).c_str(), [isa](benchmark::State& s) {
      per_frame_reward(s, isa, 640, 480);
    })->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(2000);
  }
}

const int registered = (register_all(), 0);

}  // namespace
