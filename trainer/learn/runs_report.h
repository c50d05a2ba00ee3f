#pragma once
/// @file
/// `rapl report`: one report of several `rapl eval` runs (the benchmark's rows side by side):
/// a summary table and figure of every method's ρ per run, then each run's own table and
/// data-efficiency curve. It reads the runs' report.json and never re-runs anything.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "trainer/learn/experiment.h"

namespace rapl::learn {

/// What `rapl report` takes from one run's report.json.
struct RunReport {
  std::string name;                ///< the run folder's name
  std::filesystem::path source;    ///< its report.json, canonical (symbolic links and ".." resolved)
  std::string train_set, eval_set;
  std::string eval_demos;          ///< set when the reward's demos were not the training demos
  int heldout_videos = 0, seeds = 0;
  std::vector<ExperimentRow> rows;  ///< per_seed is empty; rho_by_category as in the file
};

/// Reads `run`, a `rapl eval --out` folder or its report.json. A null number (a NaN when it was
/// written) reads as NaN. @throws std::runtime_error naming the file, and the row and field
/// when one is missing or of the wrong type, or the JSON's line and column when it does not parse.
RunReport read_run_report(const std::filesystem::path& run);

/// The runs with names told apart: a run whose folder's name another run shares is named by
/// as many of its parent folders as it takes ("x/franka-group", "y/franka-group"; one row
/// scored with two backbones). @throws std::invalid_argument when one run (the same
/// report.json) is given twice.
std::vector<RunReport> named_runs(std::vector<RunReport> runs);

/// Each method's row at its largest triplet count (the one row of a method without triplets).
std::map<std::string, const ExperimentRow*> largest_rows(const RunReport& run);

/// Writes report.md, report.json, rho-by-run.png and data-efficiency-<run>.png (for each run
/// with two or more triplet counts; in the file name, characters other than letters, digits,
/// '.', '-' and '_' become '_') into a new folder, atomically; the runs named by named_runs.
/// @throws std::invalid_argument for no run or one run given twice; std::runtime_error
/// when `out` exists (nothing is written) or gnuplot fails.
void write_runs_report(const std::vector<RunReport>& runs, const std::filesystem::path& out);

}  // namespace rapl::learn
