#pragma once
/// @file
/// Preference files (docs/formats.md): JSON Lines, one ranked triplet a line, append-only:
///   {"anchor":"ep-0012","closer":"ep-0407","farther":"ep-0033","source":"simulated",
///    "labeler":"gt-rational","time":"2026-12-14T20:00:00Z"}
/// anchor is the best of the three, closer the middle one, farther the worst.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "trainer/data/dataset.h"

namespace rapl::prefs {

/// Bad preference data; the message names the file and line.
class PreferenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Triplet {
  std::string anchor, closer, farther;
  std::string source = "simulated";  ///< simulated | human | synthetic
  std::string labeler;               ///< who ranked it, e.g. gt-rational, a user name
  std::string time;                  ///< ISO 8601 UTC

  /// True when anchor, closer and farther are three different episodes (what every triplet
  /// must be: the file reader and the trainer refuse others).
  bool names_three_episodes() const { return anchor != closer && anchor != farther && closer != farther; }
};

/// Reads and validates a preference file: each line parses, has the fields, names three
/// different episodes, and is not a repeat of an earlier triplet (same three episodes).
/// A partial last line (no newline, unparsable) is reported as such.
/// @throws PreferenceError naming file and line.
std::vector<Triplet> read_preferences(const std::filesystem::path& file);

/// The first episode a triplet names that the dataset does not have: the triplet's index (from
/// 0) and the episode, or nothing when every episode is there.
std::optional<std::pair<std::size_t, std::string>> first_missing_episode(const std::vector<Triplet>& triplets,
                                                                         const data::Manifest& manifest);

/// Checks that every triplet names episodes of the dataset. @throws PreferenceError.
void check_against(const std::vector<Triplet>& triplets, const data::Manifest& manifest,
                   const std::filesystem::path& file);

/// The episodes the triplets show, each once, in order of first appearance (anchor, closer,
/// farther of the first triplet, then of the next, ...).
std::vector<std::string> distinct_episodes(const std::vector<Triplet>& triplets);

/// One JSON line (without the newline), keys in the documented order.
std::string to_json_line(const Triplet& t);

/// Writes triplets: a new file atomically (temp + rename), or, with `append`, after checking
/// the existing file is valid, appended in one write. @throws PreferenceError when the file
/// exists and `append` is false, or the existing file is invalid.
void write_preferences(const std::filesystem::path& file, const std::vector<Triplet>& triplets,
                       bool append);

/// The simulated human: ranks by ground-truth return, perfectly (beta = infinity) or
/// Boltzmann-rationally (Plackett-Luce with weights exp(beta * return)).
struct SimulatedHumanOptions {
  int triplets = 150;
  std::uint64_t seed = 0;
  double beta = std::numeric_limits<double>::infinity();  ///< 1/temperature, per unit of return
  bool include_heldout = false;     ///< by default held-out episodes are never shown
  std::set<std::string> exclude;    ///< further episode ids never shown
  std::string time;                 ///< the "time" field of every line
};

/// Samples triplets of distinct episodes uniformly (no triplet twice) and ranks them.
/// @throws PreferenceError when the dataset has no GT returns or too few usable episodes.
std::vector<Triplet> simulate_human(const data::Manifest& manifest,
                                    const SimulatedHumanOptions& options);

/// Current UTC time as ISO 8601, or SOURCE_DATE_EPOCH's when that is set (reproducible output).
std::string utc_now_iso8601();

}  // namespace rapl::prefs
