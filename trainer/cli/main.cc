// rapl: the workstation command. Each group of subcommands lives in its own *_commands.cc.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "trainer/cli/commands.h"

namespace {

// libtorch allocates and frees tensors of tens of MB on every training step. glibc serves each
// one above its mmap threshold (at most 32 MB) with a fresh mmap, and the kernel zeroes its pages
// again every time: `rapl pretrain` spent ~40% of its CPU time in the kernel. Keeping freed memory
// in the heap instead (no mmap, no trimming) leaves the results bit-identical and made training
// 1.6 to 5 times faster here (docs/benchmarks.md). A user's own MALLOC_* settings win.
void keep_freed_memory_in_the_heap() {
#if defined(__GLIBC__)
  for (const char* v : {"MALLOC_MMAP_MAX_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "GLIBC_TUNABLES"})
    if (std::getenv(v)) return;
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 256 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory_in_the_heap();
  CLI::App app{"rapl: learn a user's visual reward from ranked video triplets (RAPL)"};
  app.require_subcommand(1);
  int status = 0;
  rapl::cli::add_sim_commands(app, &status);
  rapl::cli::add_data_commands(app, &status);
  rapl::cli::add_prefs_commands(app, &status);
  rapl::cli::add_learn_commands(app, &status);
  rapl::cli::add_export_commands(app, &status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return status;
}
