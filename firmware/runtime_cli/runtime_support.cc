#include "firmware/runtime_cli/runtime_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "firmware/frames/image_folder_source.h"
#include "firmware/frames/v4l2_camera_source.h"
#include "firmware/frames/video_file_source.h"

namespace rapl::runtime_cli {

void add_pipeline_options(CLI::App* cmd, PipelineArgs* args) {
  cmd->add_option("--artifact", args->artifact_path, "the .rapl artifact (rapl export)")->required();
  cmd->add_option("--isa", args->isa, "encoder kernels: reference, avx2, avx512vnni, neon (default: best available)");
}

bool load_artifact(const std::string& path, artifact::Artifact* out) {
  const artifact::ReadError e = artifact::read_artifact_file(path, out);
  if (!e.ok()) {
    // The reader's message names the check; it already names the file except for I/O errors.
    if (e.message.find(path) == std::string::npos)
      std::fprintf(stderr, "rapl-runtime: %s: %s\n", path.c_str(), e.message.c_str());
    else
      std::fprintf(stderr, "rapl-runtime: %s\n", e.message.c_str());
    return false;
  }
  return true;
}

bool make_pipeline(const artifact::Artifact& a, const PipelineArgs& args, reward::RewardPipeline* p) {
  reward::PipelineOptions o;
  if (!args.isa.empty()) {
    bool found = false;
    for (nn::Isa isa : nn::available_isas())
      if (args.isa == nn::to_string(isa)) o.isa = isa, found = true;
    if (!found) {
      std::string names;
      for (nn::Isa isa : nn::available_isas()) names += std::string(names.empty() ? "" : ", ") + nn::to_string(isa);
      std::fprintf(stderr, "rapl-runtime: --isa %s is not available on this machine (available: %s)\n", args.isa.c_str(),
                   names.c_str());
      return false;
    }
  }
  std::string err;
  if (!p->init(a, o, &err)) {
    std::fprintf(stderr, "rapl-runtime: %s: cannot run this artifact: %s\n", args.artifact_path.c_str(), err.c_str());
    return false;
  }
  return true;
}

std::string describe_pipeline(const reward::RewardPipeline& p) {
  const artifact::InputSpecRecord& s = p.input_spec();
  std::ostringstream o;
  o << "encoder " << s.width_px << "x" << s.height_px << "x" << s.channels << " "
    << (s.channel_order == static_cast<std::uint32_t>(artifact::ChannelOrder::kBgr) ? "BGR" : "RGB") << " ("
    << (s.resize == static_cast<std::uint32_t>(artifact::ResizeMethod::kArea) ? "area" : "bilinear") << ") -> "
    << p.embedding_dim() << ", " << p.demo_count() << " demos (";
  for (int k = 0; k < p.demo_count(); ++k) o << (k ? "/" : "") << p.references()[k].rows();
  o << " frames), eps " << p.ot_params().epsilon << ", tolerance " << p.ot_params().tolerance << ", max "
    << p.max_frames() << " frames, isa " << nn::to_string(p.encoder().isa()) << ", reward = "
    << p.reward_scale().scale << " * ot + " << p.reward_scale().offset;
  return o.str();
}

std::unique_ptr<frames::FrameSource> open_source(const SourceArgs& args) {
  std::string err;
  std::unique_ptr<frames::FrameSource> src;
  if (!args.video.empty()) {
    src = frames::open_video_file(args.video, &err);
  } else if (!args.images.empty()) {
    src = frames::open_image_folder(args.images, args.fps, &err);
  } else if (!args.camera.empty()) {
    src = frames::open_v4l2_camera(args.camera, {}, &err);
  } else {
    err = "no frame source: give --video, --images or --camera";
  }
  if (!src) std::fprintf(stderr, "rapl-runtime: %s\n", err.c_str());
  return src;
}

nlohmann::ordered_json json_number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json frame_json(const frames::CapturedFrame& f, const reward::FrameReward& r,
                                  bool with_episode) {
  nlohmann::ordered_json j;
  j["type"] = "frame";
  if (with_episode) j["episode"] = f.episode;
  j["frame"] = f.index;
  j["t_s"] = json_number(f.timestamp_s);
  j["status"] = reward::to_string(r.status);
  if (r.status == reward::FrameStatus::kOk) {
    j["index"] = r.frame_index;
    j["reward"] = json_number(r.reward);
    j["ot_reward"] = json_number(r.ot_reward);
    j["closest_demo"] = r.closest_demo;
  } else {
    j["reason"] = reward::describe(r.status);
  }
  return j;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = p * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(rank + 0.5)];
}

MemoryUsage memory_usage() {
  MemoryUsage m;
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    std::size_t kb = 0;
    if (std::sscanf(line.c_str(), "VmHWM: %zu kB", &kb) == 1) m.peak_rss_bytes = kb * 1024;
    if (std::sscanf(line.c_str(), "VmRSS: %zu kB", &kb) == 1) m.rss_bytes = kb * 1024;
  }
  return m;
}

}  // namespace rapl::runtime_cli
