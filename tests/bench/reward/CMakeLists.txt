# Benchmark of firmware/reward (built, never run by ctest). Figures and command: docs/benchmarks.md,
# docs/runtime.md.
rapl_add_benchmark(NAME reward_pipeline_bench SOURCES reward_bench.cc
  LIBS rapl_firmware_reward rapl_shared_random)
