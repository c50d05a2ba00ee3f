# rapl-runtime: the robot's reward runtime (reward, bench, inspect); one file per subcommand.
# docs/runtime.md. Built into build/<preset>/bin/ like the other programs of the project.
add_executable(rapl-runtime main.cc runtime_support.cc reward_command.cc hil_reward.cc bench_command.cc inspect_command.cc check_command.cc)
target_link_libraries(rapl-runtime PRIVATE rapl_firmware_reward rapl_firmware_frames rapl_shared_random rapl_shared_stats
  CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(rapl-runtime PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
