#pragma once
/// @file
/// Each group of `rapl` subcommands registers itself on the app; a subcommand's callback does
/// the work and throws on failure (main prints "error: ..." and exits 1). A callback that
/// finishes with a non-zero status (e.g. `data check` finding problems) stores it in *status.
#include <CLI/CLI.hpp>

namespace rapl::cli {

/// Help of --recentre on the commands that take a model's reward against demos.
inline constexpr const char* kRecentreHelp =
    "re-centre the model's standardisation on these demos (learn::recentred_on): for another embodiment's "
    "demos it removes that embodiment's feature offset; a no-op for the demos the model was trained against";

void add_sim_commands(CLI::App& app, int* status);
void add_data_commands(CLI::App& app, int* status);
void add_prefs_commands(CLI::App& app, int* status);
void add_learn_commands(CLI::App& app, int* status);
void add_export_commands(CLI::App& app, int* status);

}  // namespace rapl::cli
