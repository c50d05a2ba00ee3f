// int8 encoder latency, one thread, per ISA: the ResNet-18 topology at 112x112 and the
// trainer's small-resnet backbone at 112x112 and its small-resnet-wide variant (random weights;
// the cost does not depend on them), plus the largest conv of each alone. Run:
//   build/<dir>/bench/nn_encoder_bench --benchmark_min_time=2 --benchmark_repetitions=3
// Counters: arena_MiB (the one allocation made at init), GMAC/s; the *_latency benchmarks time
// every frame (set_input_pixels from 8-bit RGB + run + output_real, the per-frame path) and report p50/p99/max in us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "firmware/nn/encoder.h"
#include "tests/firmware/nn/random_graph.h"

namespace {

using rapl::nn::Int8Encoder;
using rapl::nn::Isa;

double graph_macs(const rapl::artifact::EncoderGraph& g) {
  double macs = 0;
  for (const auto& op : g.ops) {
    const auto& o = g.tensors[op.output];
    if (op.type == 1) macs += double(rapl::artifact::element_count(o)) * op.kernel_h * op.kernel_w * g.tensors[op.input0].dims[3];
    if (op.type == 5) macs += double(rapl::artifact::element_count(o)) * double(rapl::artifact::element_count(g.tensors[op.input0]));
  }
  return macs;
}

void run_encoder(benchmark::State& state, const rapl::nn::testing::BackboneSpec& spec, Isa isa) {
  rapl::nn::testing::RandomGraphMaker maker(42);
  const rapl::artifact::EncoderGraph g = maker.make(spec);
  Int8Encoder e;
  std::string err;
  if (e.init(g, isa, &err) != rapl::nn::EncoderStatus::kOk) {
    state.SkipWithError(err.c_str());
    return;
  }
  for (auto& v : e.input()) v = static_cast<std::int8_t>(maker.rng().below(256) - 128);
  for (auto _ : state) {
    e.run();
    benchmark::DoNotOptimize(e.output().data());
  }
  state.counters["arena_MiB"] = double(e.arena_bytes()) / (1 << 20);
  state.counters["GMAC/s"] = benchmark::Counter(graph_macs(g) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// Per-frame latency distribution, including quantizing a float frame and dequantizing the output.
void frame_latency(benchmark::State& state, const rapl::nn::testing::BackboneSpec& spec, Isa isa) {
  rapl::nn::testing::RandomGraphMaker maker(43);
  const rapl::artifact::EncoderGraph g = maker.make(spec);
  Int8Encoder e;
  std::string err;
  if (e.init(g, isa, &err) != rapl::nn::EncoderStatus::kOk) {
    state.SkipWithError(err.c_str());
    return;
  }
  const int n = spec.input_size;
  const rapl::artifact::InputSpecRecord input_spec{static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), 3, 0, 0, {0, 0}, 1.0f / 255,
                                                   {0.485f, 0.456f, 0.406f, 0}, {0.229f, 0.224f, 0.225f, 1}};
  e.set_input_spec(input_spec);
  std::vector<std::uint8_t> frame(e.input().size());
  std::vector<float> embedding(e.output_elements());
  for (auto& v : frame) v = static_cast<std::uint8_t>(maker.rng().below(256));
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    e.set_input_pixels(frame);
    e.run();
    e.output_real(embedding);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    benchmark::DoNotOptimize(embedding.data());
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) { return us[std::min(us.size() - 1, static_cast<std::size_t>(p * us.size()))]; };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.back();
}

void register_all() {
  for (Isa isa : rapl::nn::available_isas()) {
    const std::string name = rapl::nn::to_string(isa);
    benchmark::RegisterBenchmark(("resnet18_112/" + name).c_str(), [isa](benchmark::State& s) {
      run_encoder(s, rapl::nn::testing::resnet18_spec(112), isa);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
    // The shipped topology and its wider option, each as a whole and frame by frame.
    using rapl::nn::testing::BackboneSpec;
    for (const auto& [topology, spec] :
         {std::pair<std::string, BackboneSpec>{"small_resnet_112", rapl::nn::testing::small_resnet_spec(112)},
          std::pair<std::string, BackboneSpec>{"small_resnet_wide_112", rapl::nn::testing::small_resnet_wide_spec(112)}}) {
      benchmark::RegisterBenchmark((topology + "/" + name).c_str(), [isa, spec = spec](benchmark::State& s) {
        run_encoder(s, spec, isa);
      })->Unit(benchmark::kMicrosecond)->UseRealTime();
      benchmark::RegisterBenchmark((topology + "_latency/" + name).c_str(), [isa, spec = spec](benchmark::State& s) {
        frame_latency(s, spec, isa);
      })->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(isa == Isa::kReference ? 50 : 3000);
    }
  }
}

const int registered = (register_all(), 0);

}  // namespace
