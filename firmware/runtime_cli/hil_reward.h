#pragma once
/// @file
/// `rapl-runtime reward --source hil:<socket>`: many episodes from the HIL camera
/// (rapl-hil-camera) through the pipeline, reset at every episode boundary. Per frame the reward
/// (as for a video, plus the episode and the GT reward of the side channel); per episode the
/// chosen demo, the mean reward, Spearman's rho between the runtime's rewards and the GT rewards,
/// and the frames dropped at the camera and in the runtime's queue; then a summary.
#include <string>

#include "firmware/runtime_cli/runtime_support.h"

namespace rapl::runtime_cli {

struct HilRewardArgs {
  PipelineArgs pipeline;
  std::string endpoint;       ///< what follows "hil:": a socket path or tcp:<host>:<port>
  bool json = false;
  long max_frames = -1;       ///< stop after this many frames (< 0: at the camera's end of stream)
  std::size_t queue_frames = 4;
  double frame_timeout_s = 10;
};

/// @return the exit code (runtime_support.h): 0, kExitSourceError, kExitLoadError.
int run_hil_reward(const HilRewardArgs& args);

/// Splits "hil:/tmp/cam.sock" into its endpoint; false with *error for another kind.
bool parse_source_spec(const std::string& spec, std::string* endpoint, std::string* error);

}  // namespace rapl::runtime_cli
