#include "firmware/runtime_cli/hil_reward.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "firmware/frames/socket_camera_source.h"
#include "shared/stats/rank_correlation.h"

namespace rapl::runtime_cli {
namespace {

using Json = nlohmann::ordered_json;

// "0.532" or "undefined (a sequence is constant ...)".
std::string rho_text(const stats::Correlation& c) {
  if (c.status != stats::StatsStatus::kOk) return std::string("undefined (") + stats::stats_status_message(c.status) + ")";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", c.value);
  return buf;
}

// One episode as the runtime saw it; rewards and GT of the rewarded frames only.
struct EpisodeRun {
  std::int64_t number = -1;
  long read = 0, refused = 0;
  std::vector<double> online, gt;
  bool gt_seen = false;      // some frame carried a GT reward
  bool gt_complete = true;   // every rewarded frame did
};

class HilRewardRun {
 public:
  HilRewardRun(const HilRewardArgs& args, reward::RewardPipeline& p, frames::SocketCameraSource& src)
      : args_(args), p_(p), src_(src), final_(p.max_frames()) {}

  void on_frame(const frames::CapturedFrame& f);
  // Ends the open episode; `complete`: the stream moved past it (its counts are final).
  void finish_episode(bool complete);
  // Episodes the camera announced after the last one seen, none of whose frames got here.
  void report_unseen(std::int64_t before);
  void print_summary(bool source_failed);
  long frames_read() const { return read_; }

 private:
  void print_frame(const frames::CapturedFrame& f, const reward::FrameReward& r);
  void print_episode(const EpisodeRun& e, const frames::CameraEpisode* cam, bool complete, const stats::Correlation& rho_final,
                     const stats::Correlation& rho_online);

  const HilRewardArgs& args_;
  reward::RewardPipeline& p_;
  frames::SocketCameraSource& src_;
  EpisodeRun ep_;
  std::vector<double> final_;  // episode_rewards() buffer, max_frames
  long read_ = 0, rewarded_ = 0, refused_ = 0, episodes_ = 0;
  double rho_sum_ = 0;
  int rho_count_ = 0;
  std::int64_t last_seen_ = -1;
};

void HilRewardRun::on_frame(const frames::CapturedFrame& f) {
  if (f.episode != ep_.number) {  // an episode boundary: the pipeline restarts
    if (ep_.number >= 0) finish_episode(true);
    report_unseen(f.episode);
    ep_ = EpisodeRun{};
    ep_.number = f.episode;
    last_seen_ = f.episode;
    p_.reset();
  }
  ++read_;
  ++ep_.read;
  ep_.gt_seen = ep_.gt_seen || std::isfinite(f.gt_reward);
  const reward::FrameReward r = p_.push_frame(f.view());
  if (r.status == reward::FrameStatus::kOk) {
    ++rewarded_;
    ep_.online.push_back(r.reward);
    ep_.gt.push_back(f.gt_reward);
    ep_.gt_complete = ep_.gt_complete && std::isfinite(f.gt_reward);
  } else {
    ++refused_;
    ++ep_.refused;
  }
  print_frame(f, r);
}

void HilRewardRun::print_frame(const frames::CapturedFrame& f, const reward::FrameReward& r) {
  const bool ok = r.status == reward::FrameStatus::kOk;
  if (args_.json) {
    Json j = frame_json(f, r, /*with_episode=*/true);
    j["gt_reward"] = json_number(f.gt_reward);
    j["latency_us"] = json_number(r.latency.total_us);
    std::printf("%s\n", j.dump().c_str());
  } else if (ok) {
    std::printf("%4lld %6lld %8.3f %6d %10.5f %10.5f %5d %10.5f %8.1f  ok\n", static_cast<long long>(f.episode),
                static_cast<long long>(f.index), f.timestamp_s, r.frame_index, r.reward, static_cast<double>(r.ot_reward),
                r.closest_demo, f.gt_reward, r.latency.total_us);
  } else {
    std::printf("%4lld %6lld %8.3f %6s %10s %10s %5s %10.5f %8.1f  refused: %s (%s)\n", static_cast<long long>(f.episode),
                static_cast<long long>(f.index), f.timestamp_s, "-", "-", "-", "-", f.gt_reward, r.latency.total_us,
                reward::to_string(r.status), reward::describe(r.status));
  }
}

void HilRewardRun::finish_episode(bool complete) {
  const int n = p_.frame_count();
  p_.episode_rewards(std::span<double>(final_.data(), static_cast<std::size_t>(n)));
  stats::Correlation rho_final{stats::StatsStatus::kTooFewSamples, NAN}, rho_online = rho_final;
  if (ep_.gt_seen && ep_.gt_complete) {  // too few rewarded frames: kTooFewSamples, said as such
    rho_final = stats::spearman_rho(std::span<const double>(final_.data(), static_cast<std::size_t>(n)), ep_.gt);
    rho_online = stats::spearman_rho(ep_.online, ep_.gt);
  }
  if (rho_final.status == stats::StatsStatus::kOk) rho_sum_ += rho_final.value, ++rho_count_;
  ++episodes_;
  const std::optional<frames::CameraEpisode> cam = src_.episode(ep_.number);
  print_episode(ep_, cam ? &*cam : nullptr, complete, rho_final, rho_online);
}

void HilRewardRun::print_episode(const EpisodeRun& e, const frames::CameraEpisode* cam, bool complete,
                                 const stats::Correlation& rho_final, const stats::Correlation& rho_online) {
  const int n = p_.frame_count();
  double mean = 0;
  for (int t = 0; t < n; ++t) mean += final_[t] / n;
  const int demo = p_.closest_demo();
  // Counts are final once the stream has moved past the episode and the camera closed it.
  const bool counted = complete && cam && cam->ended;
  const long long dropped_camera = counted ? static_cast<long long>(cam->dropped_by_camera) : -1;
  const long long dropped_queue = counted ? static_cast<long long>(cam->frames_received - e.read) : -1;
  const bool has_gt = e.gt_seen && e.gt_complete;
  if (args_.json) {
    Json j;
    j["type"] = "episode";
    j["episode"] = e.number;
    j["id"] = cam ? cam->id : "";
    j["complete"] = counted;
    j["frames_read"] = e.read;
    j["frames_rewarded"] = n;
    j["frames_refused"] = e.refused;
    j["closest_demo"] = demo;
    j["total_cost"] = demo >= 0 ? json_number(p_.total_cost(demo)) : Json(nullptr);
    j["mean_reward"] = n > 0 ? json_number(mean) : Json(nullptr);
    j["spearman_final"] = has_gt ? json_number(rho_final.value) : Json(nullptr);
    j["spearman_online"] = has_gt ? json_number(rho_online.value) : Json(nullptr);
    j["frames_rendered"] = counted ? Json(cam->frames_rendered) : Json(nullptr);
    j["dropped_at_camera"] = counted ? Json(dropped_camera) : Json(nullptr);
    j["dropped_in_queue"] = counted ? Json(dropped_queue) : Json(nullptr);
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("episode %lld \"%s\": %ld frames read, %d rewarded, %ld refused", static_cast<long long>(e.number),
              cam ? cam->id.c_str() : "?", e.read, n, e.refused);
  if (demo >= 0) std::printf("; closest demo %d (total cost %.5f); mean reward %.5f", demo, double(p_.total_cost(demo)), mean);
  if (has_gt)
    std::printf("; spearman rho vs GT: final %s, online %s", rho_text(rho_final).c_str(), rho_text(rho_online).c_str());
  else
    std::printf("; %s", e.gt_seen ? "GT missing on some frames: no rho" : "no GT side channel");
  if (counted)
    std::printf("; %llu rendered, dropped %lld at camera, %lld in runtime queue\n",
                static_cast<unsigned long long>(cam->frames_rendered), dropped_camera, dropped_queue);
  else
    std::printf("; drop counts unknown (episode cut short)\n");
}

void HilRewardRun::report_unseen(std::int64_t before) {
  for (const frames::CameraEpisode& e : src_.episodes()) {
    if (e.number <= last_seen_ || e.number >= before) continue;
    ++episodes_;
    if (args_.json) {
      Json j;
      j["type"] = "episode";
      j["episode"] = e.number;
      j["id"] = e.id;
      j["complete"] = e.ended;
      j["frames_read"] = 0;
      j["frames_rendered"] = e.frames_rendered;
      j["dropped_at_camera"] = e.dropped_by_camera;
      j["dropped_in_queue"] = e.frames_received;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("episode %lld \"%s\": no frame reached the runtime (%llu rendered, dropped %llu at camera, %lld in "
                  "runtime queue)\n",
                  static_cast<long long>(e.number), e.id.c_str(), static_cast<unsigned long long>(e.frames_rendered),
                  static_cast<unsigned long long>(e.dropped_by_camera), static_cast<long long>(e.frames_received));
    }
    last_seen_ = e.number;
  }
}

void HilRewardRun::print_summary(bool source_failed) {
  std::uint64_t dropped_camera = 0;
  for (const frames::CameraEpisode& e : src_.episodes()) dropped_camera += e.dropped_by_camera;
  const double mean_rho = rho_count_ > 0 ? rho_sum_ / rho_count_ : NAN;
  const MemoryUsage mem = memory_usage();
  if (args_.json) {
    Json j;
    j["type"] = "summary";
    j["episodes"] = episodes_;
    j["frames_read"] = read_;
    j["frames_rewarded"] = rewarded_;
    j["frames_refused"] = refused_;
    j["dropped_at_camera"] = dropped_camera;
    j["dropped_in_queue"] = src_.dropped_in_queue();
    j["mean_spearman_final"] = json_number(mean_rho);
    j["camera_ended"] = src_.ended();
    j["memory_bytes"] = {{"peak_rss", mem.peak_rss_bytes}, {"rss", mem.rss_bytes}, {"pipeline_init", p_.allocated_bytes()}};
    j["source_error"] = source_failed ? Json(src_.error()) : Json(nullptr);
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("summary   %ld episodes, %ld frames read, %ld rewarded, %ld refused; dropped %llu at camera, %lld in "
                "runtime queue; mean spearman rho (final) over %d episodes: %.3f%s\n",
                episodes_, read_, rewarded_, refused_, static_cast<unsigned long long>(dropped_camera),
                static_cast<long long>(src_.dropped_in_queue()), rho_count_, mean_rho,
                src_.ended() ? "" : " (the camera's stream did not end)");
    std::printf("memory    VmHWM %.1f MiB, VmRSS %.1f MiB (whole process)\n", mem.peak_rss_bytes / 1048576.0,
                mem.rss_bytes / 1048576.0);
  }
}

}  // namespace

bool parse_source_spec(const std::string& spec, std::string* endpoint, std::string* error) {
  const std::size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? spec : spec.substr(0, colon);
  if (kind != "hil" || colon + 1 >= spec.size()) {
    *error = "--source " + spec + ": expected hil:<socket path> or hil:tcp:<host>:<port> (for files and devices use "
             "--video, --images or --camera)";
    return false;
  }
  *endpoint = spec.substr(colon + 1);
  return true;
}

int run_hil_reward(const HilRewardArgs& args) {
  artifact::Artifact a;
  if (!load_artifact(args.pipeline.artifact_path, &a)) return kExitLoadError;
  auto pipeline = std::make_unique<reward::RewardPipeline>();
  if (!make_pipeline(a, args.pipeline, pipeline.get())) return kExitLoadError;
  frames::SocketCameraOptions o;
  o.queue_frames = args.queue_frames;
  o.frame_timeout_ms = static_cast<int>(args.frame_timeout_s * 1000);
  std::string err;
  std::unique_ptr<frames::SocketCameraSource> src = frames::SocketCameraSource::open(args.endpoint, o, &err);
  if (!src) {
    std::fprintf(stderr, "rapl-runtime: %s\n", err.c_str());
    return kExitLoadError;
  }
  if (!args.json) {
    std::printf("artifact  %s: %s\n", args.pipeline.artifact_path.c_str(), describe_pipeline(*pipeline).c_str());
    std::printf("source    %s\n", src->describe().c_str());
    std::printf("%4s %6s %8s %6s %10s %10s %5s %10s %8s  %s\n", "ep", "frame", "t_s", "index", "reward", "ot_reward", "demo",
                "gt", "total_us", "status");
  }
  HilRewardRun run(args, *pipeline, *src);
  frames::CapturedFrame f;
  frames::SourceStatus s = frames::SourceStatus::kOk;
  while ((args.max_frames < 0 || run.frames_read() < args.max_frames) && (s = src->next(&f)) == frames::SourceStatus::kOk)
    run.on_frame(f);
  const bool source_failed = s == frames::SourceStatus::kError || s == frames::SourceStatus::kTimeout;
  if (run.frames_read() > 0) run.finish_episode(s == frames::SourceStatus::kEndOfStream);
  if (s == frames::SourceStatus::kEndOfStream) run.report_unseen(std::numeric_limits<std::int64_t>::max());
  run.print_summary(source_failed);
  std::fflush(stdout);
  if (source_failed) {
    std::fprintf(stderr, "rapl-runtime: %s\n", src->error().c_str());
    return kExitSourceError;
  }
  return 0;
}

}  // namespace rapl::runtime_cli
