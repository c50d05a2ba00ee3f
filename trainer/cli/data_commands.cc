// rapl data check
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "trainer/cli/commands.h"
#include "trainer/data/dataset.h"
#include "trainer/sim/selection.h"

namespace rapl::cli {

void add_data_commands(CLI::App& app, int* status) {
  CLI::App* data_cmd = app.add_subcommand("data", "datasets");
  data_cmd->require_subcommand(1);
  auto dir = std::make_shared<std::filesystem::path>();
  CLI::App* check = data_cmd->add_subcommand("check", "validate a dataset (manifest, videos, states)");
  check->add_option("dataset", *dir, "dataset folder")->required();
  check->callback([dir, status] {
    const auto problems = data::check_dataset(*dir);
    for (const auto& p : problems)
      std::fprintf(stderr, "error: %s: %s\n", p.where.c_str(), p.what.c_str());
    if (!problems.empty()) {
      std::fprintf(stderr, "%s: %zu problem(s)\n", dir->c_str(), problems.size());
      *status = 1;
      return;
    }
    const auto m = data::read_manifest(*dir);
    std::size_t frames = 0, heldout = 0;
    for (const auto& e : m.episodes) {
      frames += static_cast<std::size_t>(e.length);
      heldout += e.split == "heldout";
    }
    std::printf("%s: ok: %s/%s/%s, %s set, %zu episodes (%zu held out), %zu frames, %dx%d @ %g fps\n",
                dir->c_str(), m.world.c_str(), m.task.c_str(), m.embodiment.c_str(), m.kind.c_str(),
                m.episodes.size(), heldout, frames, m.width, m.height, m.fps);
    // How evenly the GT returns spread: the recorders aim for uniform on mixed sets (docs/cli.md);
    // expert sets keep the best returns only.
    if (m.kind == "expert") return;
    std::vector<double> returns;
    for (const auto& e : m.episodes)
      if (std::isfinite(e.gt_return)) returns.push_back(e.gt_return);
    if (returns.empty()) return;
    const sim::ReturnSpread s = sim::return_spread(returns);
    std::string counts;
    for (int c : s.counts) counts += (counts.empty() ? "" : " ") + std::to_string(c);
    const std::string of = returns.size() == m.episodes.size() ? ""
        : " (" + std::to_string(returns.size()) + " of " + std::to_string(m.episodes.size()) + " episodes have GT)";
    std::printf("%s: GT returns%s %.3g to %.3g, 10 equal bins [%s], largest bin %.0f%% (uniform 10%%), "
                "KS distance to uniform %.3f\n",
                dir->c_str(), of.c_str(), s.min, s.max, counts.c_str(), 100 * s.largest_share, s.ks_distance);
  });
}

}  // namespace rapl::cli
