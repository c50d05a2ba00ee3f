#pragma once
/// @file
/// A progress line for long work: "record  120/400 episodes  35.2/s  ETA 8s", on stderr,
/// rewritten in place on a terminal and printed every few seconds otherwise (logs, CI).
#include <chrono>
#include <cstddef>
#include <string>

namespace rapl::cli {

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string unit);
  /// Sets the number of items done; prints when due.
  void update(std::size_t done);
  /// Prints the final line with the total time.
  void finish();
  /// Sets the number of items done and prints a line that stays: `text`, then the progress so
  /// far, e.g. "eval  150 triplets, seed 2/10, run 2/10: rapl rho 0.418  (300/1500 triplets,
  /// 128s, 2.3/s, ETA 512s)". For long work whose steps each end in a result worth keeping; on a terminal it
  /// replaces the bar. Silenced by RAPL_QUIET like the bar.
  void report(std::size_t done, const std::string& text);

 private:
  void print(bool final_line);
  double elapsed() const;
  double eta() const;
  std::string label_, unit_;
  std::size_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_print_;
  bool tty_;
  bool quiet_;
};

}  // namespace rapl::cli
