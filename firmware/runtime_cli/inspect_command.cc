// rapl-runtime inspect: what an artifact holds (the text of rapl inspect).
#include <cstdio>
#include <memory>
#include <string>

#include "firmware/runtime_cli/commands.h"
#include "firmware/runtime_cli/runtime_support.h"

namespace rapl::runtime_cli {

void add_inspect_command(CLI::App& app, int* status) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("inspect", "print the sections, encoder, reference set and OT parameters of an artifact");
  cmd->add_option("--artifact,artifact", *path, "the .rapl artifact")->required();
  cmd->callback([path, status] {
    artifact::Artifact a;
    if (!load_artifact(*path, &a)) {
      *status = kExitLoadError;
      return;
    }
    std::fputs(artifact::describe_artifact(a).c_str(), stdout);
  });
}

}  // namespace rapl::runtime_cli
