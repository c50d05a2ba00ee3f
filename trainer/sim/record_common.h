#pragma once
/// @file
/// What recording a dataset does in every world: check the options, simulate candidates
/// headless, keep a uniform-return (or, for experts, top-return) subset with a spread held-out
/// split, render and write the kept episodes. A world supplies how to simulate one candidate
/// and how to render a snapshot; its Episode type needs snapshots, rewards, gt_return and
/// behaviour.{tag, category}, and privileged_state(snapshot) / category_name(category) are
/// found in the world's namespace.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "shared/random/rng.h"
#include "trainer/cli/progress.h"
#include "trainer/data/dataset.h"
#include "trainer/sim/record.h"
#include "trainer/sim/selection.h"

namespace rapl::sim {

/// @throws std::invalid_argument for out-of-range options; `world_note` ends the image-size
/// message (e.g. " for the arm world").
void check_record_options(const RecordOptions& o, int max_image_size, const std::string& world_note);

/// "ep-0000", "ep-0001", ...
std::string episode_id(std::size_t i);

/// Which candidates a dataset keeps. Only their returns are held: the kept episodes are
/// simulated again when written (deterministic in their seed), so memory does not grow with
/// the number of candidates.
struct KeptCandidates {
  std::vector<double> returns;      ///< per candidate
  std::vector<std::size_t> chosen;  ///< indices into the candidates, ascending
  std::vector<bool> heldout;        ///< per chosen episode
};

/// Candidate i's generator: rng(seed).fork(i).
inline Rng candidate_rng(const RecordOptions& o, std::size_t i) { return Rng(o.seed).fork(i); }

/// Simulates candidate_factor * episodes candidates, candidate i from candidate_rng(o, i), and
/// chooses which to keep. `simulate(Rng&)` returns one Episode; only its return is kept.
template <class Simulate>
KeptCandidates simulate_and_choose(const RecordOptions& o, Simulate&& simulate) {
  const std::size_t n = static_cast<std::size_t>(o.episodes);
  const std::size_t n_candidates = n * static_cast<std::size_t>(o.candidate_factor);
  KeptCandidates kept;
  kept.returns.reserve(n_candidates);
  cli::Progress progress("simulate", n_candidates, "candidates");
  for (std::size_t i = 0; i < n_candidates; ++i) {
    Rng episode_rng = candidate_rng(o, i);
    kept.returns.push_back(simulate(episode_rng).gt_return);
    if (o.progress) progress.update(i + 1);
  }
  if (o.progress) progress.finish();
  kept.chosen = o.expert ? select_top(kept.returns, n) : select_uniform(kept.returns, n);
  std::vector<double> kept_returns;
  for (std::size_t i : kept.chosen) kept_returns.push_back(kept.returns[i]);
  kept.heldout = spread_heldout(kept_returns, static_cast<std::size_t>(o.heldout));
  return kept;
}

/// Simulates each chosen episode again, renders and writes it, then commits the dataset.
/// `simulate` is simulate_and_choose's; `render(snapshot)` returns a frame of the dataset's
/// size. Returns the number of episodes written. @throws std::logic_error when an episode
/// simulated again does not give its first return (the simulation would not be deterministic).
template <class Simulate, class Render>
int write_chosen(const RecordOptions& o, const KeptCandidates& kept, data::DatasetWriter& writer,
                 Simulate&& simulate, Render&& render) {
  cli::Progress progress("record", kept.chosen.size(), "episodes");
  for (std::size_t k = 0; k < kept.chosen.size(); ++k) {
    Rng episode_rng = candidate_rng(o, kept.chosen[k]);
    const auto ep = simulate(episode_rng);
    if (ep.gt_return != kept.returns[kept.chosen[k]])
      throw std::logic_error("record: candidate " + std::to_string(kept.chosen[k]) +
                             " simulated again gives another return; the simulation is not deterministic");
    std::vector<cv::Mat> frames;
    std::vector<std::vector<double>> states;
    frames.reserve(ep.snapshots.size());
    for (const auto& s : ep.snapshots) {
      frames.push_back(render(s));
      states.push_back(privileged_state(s));
    }
    data::EpisodeEntry entry;
    entry.id = episode_id(k);
    entry.gt_return = ep.gt_return;
    entry.behaviour = ep.behaviour.tag;
    entry.category = std::string(category_name(ep.behaviour.category));
    entry.split = kept.heldout[k] ? "heldout" : "train";
    writer.add_episode(std::move(entry), frames, states, ep.rewards);
    if (o.progress) progress.update(k + 1);
  }
  writer.commit();
  if (o.progress) progress.finish();
  return static_cast<int>(kept.chosen.size());
}

}  // namespace rapl::sim
