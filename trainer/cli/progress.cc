#include "trainer/cli/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace rapl::cli {

Progress::Progress(std::string label, std::size_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total),
      start_(std::chrono::steady_clock::now()), last_print_(start_),
      tty_(::isatty(STDERR_FILENO) != 0), quiet_(std::getenv("RAPL_QUIET") != nullptr) {}

void Progress::update(std::size_t done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const auto interval = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
  if (now - last_print_ >= interval) {
    last_print_ = now;
    print(false);
  }
}

void Progress::finish() {
  done_ = total_;
  print(true);
}

void Progress::report(std::size_t done, const std::string& text) {
  done_ = done;
  last_print_ = std::chrono::steady_clock::now();
  if (quiet_) return;
  const double t = elapsed();
  std::fprintf(stderr, "%s%s  (%zu/%zu %s, %.0fs, %.1f/s, ETA %.0fs)\n", tty_ ? "\r\033[K" : "",
               text.c_str(), done_, total_, unit_.c_str(), t, t > 0 ? done_ / t : 0.0, eta());
  std::fflush(stderr);
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

// Items left at the rate so far; 0 when everything is done or nothing is yet.
double Progress::eta() const {
  if (done_ == 0 || done_ >= total_) return 0.0;
  return elapsed() * static_cast<double>(total_ - done_) / static_cast<double>(done_);
}

void Progress::print(bool final_line) {
  if (quiet_) return;
  const double t = elapsed();
  const double rate = t > 0 ? static_cast<double>(done_) / t : 0.0;
  char line[256];
  if (final_line) {
    std::snprintf(line, sizeof line, "%s  %zu %s in %.1fs (%.1f/s)", label_.c_str(), done_,
                  unit_.c_str(), t, rate);
  } else {
    std::snprintf(line, sizeof line, "%s  %zu/%zu %s  %.1f/s  ETA %.0fs", label_.c_str(), done_,
                  total_, unit_.c_str(), rate, eta());
  }
  if (tty_) std::fprintf(stderr, "\r\033[K%s%s", line, final_line ? "\n" : "");
  else std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
}

}  // namespace rapl::cli
