// rapl-runtime: the robot's reward runtime. `reward` streams a video / image folder / camera / the
// HIL camera's socket through the int8 encoder and the streaming OT reward of an artifact; `bench` measures per-stage
// latency and memory; `inspect` prints what an artifact holds; `check` compares
// an artifact with the trainer's float model on the same videos. docs/runtime.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "firmware/runtime_cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"rapl-runtime: per-frame OT reward on the robot (int8 encoder, streaming Sinkhorn)"};
  app.require_subcommand(1);
  int status = 0;
  rapl::runtime_cli::add_reward_command(app, &status);
  rapl::runtime_cli::add_bench_command(app, &status);
  rapl::runtime_cli::add_inspect_command(app, &status);
  rapl::runtime_cli::add_check_command(app, &status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rapl-runtime: error: %s\n", e.what());
    return 1;
  }
  return status;
}
