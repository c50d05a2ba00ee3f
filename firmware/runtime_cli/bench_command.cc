// rapl-runtime bench: per-stage latency percentiles of the per-frame path on this machine, one
// thread, with the artifact given, plus the process's peak memory. Frames are decoded into memory
// before timing (a video's frames, cycled; or seeded synthetic frames), so decoding is not timed.
#include <nlohmann/json.hpp>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "firmware/frames/video_file_source.h"
#include "firmware/runtime_cli/commands.h"
#include "firmware/runtime_cli/runtime_support.h"
#include "shared/random/rng.h"

namespace rapl::runtime_cli {
namespace {

struct BenchArgs {
  PipelineArgs pipeline;
  std::string video;
  long frames = 2000;
  long warmup = 50;
  int width = 0, height = 0;  // synthetic frame size; 0: the input spec's
  bool json = false;
};

// CPU time of this thread, microseconds: excludes preemption by other processes, which dominates
// the wall-time tail on a shared machine.
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Seeded frames with structure at every scale (a moving gradient plus noise), BGR.
std::vector<cv::Mat> synthetic_frames(int w, int h, int count) {
  Rng rng(20261214);
  std::vector<cv::Mat> out;
  for (int k = 0; k < count; ++k) {
    cv::Mat m(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        auto& p = m.at<cv::Vec3b>(y, x);
        const int noise = static_cast<int>(rng.below(32));
        p[0] = static_cast<uchar>((x * 255 / w + 5 * k + noise) % 256);
        p[1] = static_cast<uchar>((y * 255 / h + noise) % 256);
        p[2] = static_cast<uchar>((128 + 3 * k + noise) % 256);
      }
    out.push_back(m);
  }
  return out;
}

int run_bench(const BenchArgs& args) {
  artifact::Artifact a;
  if (!load_artifact(args.pipeline.artifact_path, &a)) return kExitLoadError;
  auto pipeline = std::make_unique<reward::RewardPipeline>();
  if (!make_pipeline(a, args.pipeline, pipeline.get())) return kExitLoadError;
  reward::RewardPipeline& p = *pipeline;
  std::vector<cv::Mat> frames;
  std::string what;
  int episode_length = p.max_frames();
  if (!args.video.empty()) {
    std::string err;
    auto src = frames::open_video_file(args.video, &err);
    if (!src) {
      std::fprintf(stderr, "rapl-runtime: %s\n", err.c_str());
      return kExitLoadError;
    }
    frames::CapturedFrame f;
    frames::SourceStatus s;
    while ((s = src->next(&f)) == frames::SourceStatus::kOk) frames.push_back(f.image.clone());
    if (s == frames::SourceStatus::kError || frames.empty()) {
      std::fprintf(stderr, "rapl-runtime: %s\n", frames.empty() && s != frames::SourceStatus::kError ? (args.video + ": no frames").c_str() : src->error().c_str());
      return kExitSourceError;
    }
    episode_length = std::min<int>(episode_length, static_cast<int>(frames.size()));
    what = src->describe();
  } else {
    const int w = args.width > 0 ? args.width : static_cast<int>(p.input_spec().width_px);
    const int h = args.height > 0 ? args.height : static_cast<int>(p.input_spec().height_px);
    frames = synthetic_frames(w, h, 50);
    what = "50 synthetic " + std::to_string(w) + "x" + std::to_string(h) + " BGR frames, cycled";
  }

  std::vector<double> pre, enc, otl, total, cpu;
  pre.reserve(args.frames);
  enc.reserve(args.frames);
  otl.reserve(args.frames);
  total.reserve(args.frames);
  cpu.reserve(args.frames);
  long refused = 0, iterations_sum = 0;
  int iterations_max = 0, not_converged = 0;
  // Episodes of episode_length frames: a video is replayed from its start at every episode.
  for (long n = 0, pos = 0; n < args.warmup + args.frames; ++n, pos = (pos + 1) % episode_length) {
    if (pos == 0) p.reset();
    const frames::FrameView view = frames::view_of(frames[pos % static_cast<long>(frames.size())]);
    const double c0 = thread_cpu_us();
    const reward::FrameReward r = p.push_frame(view);
    const double c1 = thread_cpu_us();
    if (n < args.warmup) continue;
    if (r.status != reward::FrameStatus::kOk) {
      ++refused;
      continue;
    }
    pre.push_back(r.latency.preprocess_us);
    enc.push_back(r.latency.encode_us);
    otl.push_back(r.latency.ot_us);
    total.push_back(r.latency.total_us);
    cpu.push_back(c1 - c0);
    iterations_sum += r.iterations;
    iterations_max = std::max(iterations_max, r.iterations);
    not_converged += !r.converged;
  }
  const MemoryUsage mem = memory_usage();
  const double mib = 1.0 / (1 << 20);
  struct Row {
    const char* name;
    const std::vector<double>* v;
  };
  const Row rows[] = {{"preprocess", &pre}, {"encode", &enc}, {"ot", &otl}, {"total", &total}, {"total_cpu", &cpu}};
  if (args.json) {
    nlohmann::ordered_json j;
    j["artifact"] = args.pipeline.artifact_path;
    j["isa"] = nn::to_string(p.encoder().isa());
    j["frames"] = static_cast<long>(total.size());
    j["refused"] = refused;
    j["episode_length"] = episode_length;
    for (const Row& r : rows)
      j["latency_us"][r.name] = {{"p50", percentile(*r.v, 0.5)}, {"p90", percentile(*r.v, 0.9)},
                                 {"p99", percentile(*r.v, 0.99)}, {"max", percentile(*r.v, 1.0)}};
    j["ot_iterations"] = {{"max", iterations_max},
                          {"mean", total.empty() ? 0.0 : double(iterations_sum) / total.size()},
                          {"not_converged", not_converged}};
    j["memory_bytes"] = {{"peak_rss", mem.peak_rss_bytes}, {"rss", mem.rss_bytes},
                         {"pipeline_init", p.allocated_bytes()}, {"encoder_arena", p.encoder().arena_bytes()}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("artifact  %s: %s\n", args.pipeline.artifact_path.c_str(), describe_pipeline(p).c_str());
  std::printf("frames    %s; %zu timed after %ld warm-up, episodes of %d frames, one thread\n", what.c_str(), total.size(),
              args.warmup, episode_length);
  std::printf("%-11s %9s %9s %9s %9s\n", "stage (us)", "p50", "p90", "p99", "max");
  for (const Row& r : rows)
    std::printf("%-11s %9.1f %9.1f %9.1f %9.1f\n", r.name, percentile(*r.v, 0.5), percentile(*r.v, 0.9),
                percentile(*r.v, 0.99), percentile(*r.v, 1.0));
  std::printf("OT iterations per frame: max %d, mean %.1f, not converged %d; refused frames %ld\n", iterations_max,
              total.empty() ? 0.0 : double(iterations_sum) / total.size(), not_converged, refused);
  std::printf("memory    VmHWM %.1f MiB, VmRSS %.1f MiB (whole process); allocated by the pipeline at init %.2f MiB "
              "(encoder arena %.2f MiB)\n",
              mem.peak_rss_bytes * mib, mem.rss_bytes * mib, p.allocated_bytes() * mib, p.encoder().arena_bytes() * mib);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, int* status) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "per-stage latency percentiles (p50/p90/p99/max) and peak memory");
  add_pipeline_options(cmd, &args->pipeline);
  cmd->add_option("--frames", args->frames, "frames to time")->check(CLI::Range(1L, 100000000L));
  cmd->add_option("--warmup", args->warmup, "untimed frames first")->check(CLI::Range(0L, 1000000L));
  cmd->add_option("--video", args->video, "time on this video's frames (decoded first), else synthetic frames");
  cmd->add_option("--width", args->width, "synthetic frame width (default: the input spec's)")->check(CLI::Range(1, 8192));
  cmd->add_option("--height", args->height, "synthetic frame height")->check(CLI::Range(1, 8192));
  cmd->add_flag("--json", args->json, "one JSON object instead of the table");
  cmd->callback([args, status] { *status = run_bench(*args); });
}

}  // namespace rapl::runtime_cli
