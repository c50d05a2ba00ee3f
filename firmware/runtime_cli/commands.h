#pragma once
/// @file
/// Each rapl-runtime subcommand registers itself on the app; its callback stores the exit code in
/// *status (runtime_support.h lists the codes).
#include <CLI/CLI.hpp>

namespace rapl::runtime_cli {

void add_reward_command(CLI::App& app, int* status);
void add_bench_command(CLI::App& app, int* status);
void add_inspect_command(CLI::App& app, int* status);
void add_check_command(CLI::App& app, int* status);

}  // namespace rapl::runtime_cli
