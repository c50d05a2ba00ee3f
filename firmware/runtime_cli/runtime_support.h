#pragma once
/// @file
/// What the rapl-runtime subcommands share: loading the artifact and building the pipeline (with
/// the reader's message on failure), opening the frame source named by the options, latency
/// percentiles and the process's memory from /proc/self/status.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware/frames/frame_source.h"
#include "firmware/reward/reward_pipeline.h"
#include "shared/artifact/artifact.h"

namespace rapl::runtime_cli {

/// Exit codes: 0 success; 1 a frame source failed part-way (what was read is still reported);
/// 2 the artifact could not be loaded or run, or the source could not be opened.
inline constexpr int kExitSourceError = 1;
inline constexpr int kExitLoadError = 2;

/// Options every subcommand that runs the pipeline has.
struct PipelineArgs {
  std::string artifact_path;
  std::string isa;  ///< empty: best available
};
void add_pipeline_options(CLI::App* cmd, PipelineArgs* args);

/// Reads the artifact; on failure prints "rapl-runtime: <path>: <reader message>" to stderr
/// (e.g. "robot.rapl: bad checksum: section 2 (encoder weights) CRC32C mismatch").
bool load_artifact(const std::string& path, artifact::Artifact* out);
/// Builds the pipeline; on failure prints the reason. @return false on failure.
bool make_pipeline(const artifact::Artifact& a, const PipelineArgs& args, reward::RewardPipeline* p);
/// One line: "encoder 112x112x3 RGB (area) -> 32, 10 demos x 50 frames, eps 0.1, max 64 frames, isa avx2".
std::string describe_pipeline(const reward::RewardPipeline& p);

/// Which source to read: exactly one of the three is non-empty.
struct SourceArgs {
  std::string video, images, camera;
  double fps = 0;  ///< image folders: frame rate for timestamps
};
/// @return nullptr after printing the error.
std::unique_ptr<frames::FrameSource> open_source(const SourceArgs& args);

/// A JSON number, or null for a non-finite value.
nlohmann::ordered_json json_number(double v);

/// The JSON line of one frame that `reward` (video, images, camera, HIL camera) prints:
/// type, [episode,] frame, t_s, status, then index, reward, ot_reward, closest_demo for a
/// rewarded frame or the reason it was refused. Callers append their own fields.
nlohmann::ordered_json frame_json(const frames::CapturedFrame& f, const reward::FrameReward& r,
                                  bool with_episode);

/// p in [0, 1] of the values (sorted copy; nearest rank). 0 for an empty input.
double percentile(std::vector<double> v, double p);

/// VmHWM (peak resident set) and VmRSS of this process, bytes; 0 if /proc is unavailable.
struct MemoryUsage {
  std::size_t peak_rss_bytes = 0;
  std::size_t rss_bytes = 0;
};
MemoryUsage memory_usage();

}  // namespace rapl::runtime_cli
