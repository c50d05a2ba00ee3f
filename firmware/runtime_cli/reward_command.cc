// rapl-runtime reward: one episode (a video, an image folder or a camera) through the pipeline;
// per-frame reward, closest demo and latency as a table or JSON lines, then an end-of-episode
// summary with the final per-frame rewards and their agreement with the offline solve. With
// --source hil:<socket>, the HIL camera's episodes instead (hil_reward.cc).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "firmware/runtime_cli/commands.h"
#include "firmware/runtime_cli/hil_reward.h"
#include "firmware/runtime_cli/runtime_support.h"
#include "shared/ot/sinkhorn.h"

namespace rapl::runtime_cli {
namespace {

struct RewardArgs {
  PipelineArgs pipeline;
  SourceArgs source;
  std::string source_spec;  ///< --source hil:<socket>: the HIL camera, many episodes (hil_reward.h)
  bool json = false;
  long max_frames = -1;
  std::size_t queue_frames = 4;
  double frame_timeout_s = 10;
};

int run_hil(const RewardArgs& args) {
  HilRewardArgs h;
  h.pipeline = args.pipeline;
  h.json = args.json;
  h.max_frames = args.max_frames;
  h.queue_frames = args.queue_frames;
  h.frame_timeout_s = args.frame_timeout_s;
  std::string err;
  if (!parse_source_spec(args.source_spec, &h.endpoint, &err)) throw CLI::ValidationError(err);
  return run_hil_reward(h);
}

int run_reward(const RewardArgs& args) {
  artifact::Artifact a;
  if (!load_artifact(args.pipeline.artifact_path, &a)) return kExitLoadError;
  auto pipeline = std::make_unique<reward::RewardPipeline>();
  if (!make_pipeline(a, args.pipeline, pipeline.get())) return kExitLoadError;
  std::unique_ptr<frames::FrameSource> src = open_source(args.source);
  if (!src) return kExitLoadError;
  reward::RewardPipeline& p = *pipeline;
  if (!args.json) {
    std::printf("artifact  %s: %s\n", args.pipeline.artifact_path.c_str(), describe_pipeline(p).c_str());
    std::printf("source    %s\n", src->describe().c_str());
    std::printf("%6s %8s %6s %10s %10s %5s %8s %8s %8s %8s  %s\n", "frame", "t_s", "index", "reward", "ot_reward", "demo",
                "pre_us", "enc_us", "ot_us", "total_us", "status");
  }
  p.reset();
  frames::CapturedFrame f;
  frames::SourceStatus s = frames::SourceStatus::kOk;
  long read = 0, refused = 0;
  while ((args.max_frames < 0 || read < args.max_frames) && (s = src->next(&f)) == frames::SourceStatus::kOk) {
    ++read;
    const reward::FrameReward r = p.push_frame(f.view());
    const bool ok = r.status == reward::FrameStatus::kOk;
    refused += !ok;
    if (args.json) {
      nlohmann::ordered_json j = frame_json(f, r, /*with_episode=*/false);
      if (ok) {
        j["total_cost"] = json_number(r.total_cost);
        j["iterations"] = r.iterations;
        j["converged"] = r.converged;
      }
      j["latency_us"] = {{"preprocess", r.latency.preprocess_us},
                         {"encode", r.latency.encode_us},
                         {"ot", r.latency.ot_us},
                         {"total", r.latency.total_us}};
      std::printf("%s\n", j.dump().c_str());
    } else if (ok) {
      std::printf("%6lld %8.3f %6d %10.5f %10.5f %5d %8.1f %8.1f %8.1f %8.1f  ok\n", static_cast<long long>(f.index),
                  f.timestamp_s, r.frame_index, r.reward, static_cast<double>(r.ot_reward), r.closest_demo,
                  r.latency.preprocess_us, r.latency.encode_us, r.latency.ot_us, r.latency.total_us);
    } else {
      std::printf("%6lld %8.3f %6s %10s %10s %5s %8.1f %8.1f %8.1f %8.1f  refused: %s (%s)\n",
                  static_cast<long long>(f.index), f.timestamp_s, "-", "-", "-", "-", r.latency.preprocess_us,
                  r.latency.encode_us, r.latency.ot_us, r.latency.total_us, reward::to_string(r.status),
                  reward::describe(r.status));
    }
  }
  const bool source_failed = read != args.max_frames && s == frames::SourceStatus::kError;

  // End of episode: final rewards, and the offline solve (double, the artifact's own tolerance) on
  // the same embeddings as a check of the streaming result.
  const int n = p.frame_count();
  std::vector<double> final_rewards(n);
  std::vector<float> final_ot(n);
  p.episode_rewards(final_rewards);
  p.episode_ot_rewards(final_ot);
  double offline_diff = NAN;
  int offline_demo = -1;
  if (n > 0) {
    ot::Matrix<double> x(n, p.embedding_dim());
    for (int t = 0; t < n; ++t)
      for (int j = 0; j < p.embedding_dim(); ++j) x(t, j) = p.embedding(t)[j];
    std::vector<ot::Matrix<double>> refs;
    for (const auto& m : p.references()) refs.push_back(m.cast<double>());
    ot::SinkhornParams dp = p.ot_params();
    dp.tolerance = std::min(a.ot.tolerance, 1e-9);
    dp.max_iterations = std::max<int>(dp.max_iterations, 10000);
    const auto off = ot::solve_against_closest_reference<double>(x, refs, dp);
    if (off.status == ot::OtStatus::kOk) {
      offline_demo = off.reference_index;
      offline_diff = 0;
      for (int t = 0; t < n; ++t) offline_diff = std::max(offline_diff, std::fabs(final_ot[t] - off.best.row_reward(t)));
    }
  }
  double mean = 0;
  for (double v : final_rewards) mean += v / std::max(1, n);
  const int demo = p.closest_demo();
  if (args.json) {
    nlohmann::ordered_json j;
    j["type"] = "summary";
    j["source"] = src->describe();
    j["frames_read"] = read;
    j["frames_rewarded"] = n;
    j["frames_refused"] = refused;
    j["closest_demo"] = demo;
    j["total_cost"] = demo >= 0 ? json_number(p.total_cost(demo)) : nlohmann::ordered_json(nullptr);
    j["mean_reward"] = n > 0 ? json_number(mean) : nlohmann::ordered_json(nullptr);
    j["episode_rewards"] = nlohmann::ordered_json::array();
    for (double v : final_rewards) j["episode_rewards"].push_back(json_number(v));
    j["episode_ot_rewards"] = nlohmann::ordered_json::array();
    for (float v : final_ot) j["episode_ot_rewards"].push_back(json_number(v));
    j["offline_closest_demo"] = offline_demo;
    j["offline_max_abs_diff"] = json_number(offline_diff);
    const MemoryUsage mem = memory_usage();
    j["memory_bytes"] = {{"peak_rss", mem.peak_rss_bytes}, {"rss", mem.rss_bytes}, {"pipeline_init", p.allocated_bytes()}};
    j["source_error"] = source_failed ? nlohmann::ordered_json(src->error()) : nlohmann::ordered_json(nullptr);
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("summary   %ld frames read, %d rewarded, %ld refused", read, n, refused);
    if (demo >= 0) std::printf("; closest demo %d (total cost %.5f); mean reward %.5f", demo, double(p.total_cost(demo)), mean);
    std::printf("\n");
    if (n > 0) {
      std::printf("episode rewards (final plan, published scale):");
      for (int t = 0; t < n; ++t) std::printf("%s%.5f", t % 10 ? " " : "\n  ", final_rewards[t]);
      std::printf("\noffline check: closest demo %d, max |streaming - offline (double)| OT reward = %.2e over %d frames\n",
                  offline_demo, offline_diff, n);
    }
    const MemoryUsage mem = memory_usage();
    std::printf("memory    VmHWM %.1f MiB, VmRSS %.1f MiB (whole process); allocated by the pipeline at init %.2f MiB\n",
                mem.peak_rss_bytes / 1048576.0, mem.rss_bytes / 1048576.0, p.allocated_bytes() / 1048576.0);
  }
  std::fflush(stdout);
  if (source_failed) {
    std::fprintf(stderr, "rapl-runtime: %s\n", src->error().c_str());
    return kExitSourceError;
  }
  return 0;
}

}  // namespace

void add_reward_command(CLI::App& app, int* status) {
  auto args = std::make_shared<RewardArgs>();
  CLI::App* cmd = app.add_subcommand("reward", "per-frame reward of one episode (video, image folder or camera) "
                                                "or of the HIL camera's episodes");
  add_pipeline_options(cmd, &args->pipeline);
  auto* video = cmd->add_option("--video", args->source.video, "a video file (e.g. a dataset's episodes/ep-0000.avi)");
  auto* images = cmd->add_option("--images", args->source.images, "a folder of images, read in sorted name order");
  auto* camera = cmd->add_option("--camera", args->source.camera, "a V4L2 camera device, e.g. /dev/video0");
  auto* source = cmd->add_option("--source", args->source_spec,
                                 "hil:<socket path> or hil:tcp:<host>:<port>: episodes from rapl-hil-camera");
  video->excludes(images)->excludes(camera)->excludes(source);
  images->excludes(camera)->excludes(source);
  camera->excludes(source);
  cmd->add_option("--queue-frames", args->queue_frames, "--source hil: frames held before the oldest is dropped")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--frame-timeout-s", args->frame_timeout_s, "--source hil: fail when no frame comes for this long")
      ->check(CLI::Range(0.001, 86400.0));
  cmd->add_option("--fps", args->source.fps, "frame rate of an image folder (timestamps)");
  cmd->add_option("--max-frames", args->max_frames, "stop after this many frames (a camera runs until stopped)");
  cmd->add_flag("--json", args->json, "JSON lines (one per frame, then a summary) instead of a table");
  cmd->callback([args, status, video, images, camera, source] {
    if (video->count() + images->count() + camera->count() + source->count() != 1)
      throw CLI::ValidationError("give one frame source: --video, --images, --camera or --source hil:<socket>");
    *status = source->count() ? run_hil(*args) : run_reward(*args);
  });
}

}  // namespace rapl::runtime_cli
