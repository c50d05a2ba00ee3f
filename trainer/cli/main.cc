// rapl: the workstation command. Each group of subcommands lives in its own *_commands.cc.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "trainer/cli/commands.h"

int main(int argc, char** argv) {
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
