#include "trainer/prefs/preferences.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "shared/random/rng.h"
#include "trainer/io/atomic_file.h"

namespace rapl::prefs {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

std::string key_of(const Triplet& t) {
  std::vector<std::string> ids = {t.anchor, t.closer, t.farther};
  std::sort(ids.begin(), ids.end());
  return ids[0] + "|" + ids[1] + "|" + ids[2];
}

}  // namespace

std::vector<std::string> distinct_episodes(const std::vector<Triplet>& triplets) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& t : triplets)
    for (const auto* id : {&t.anchor, &t.closer, &t.farther})
      if (seen.insert(*id).second) out.push_back(*id);
  return out;
}

std::string to_json_line(const Triplet& t) {
  ordered_json j;
  j["anchor"] = t.anchor;
  j["closer"] = t.closer;
  j["farther"] = t.farther;
  j["source"] = t.source;
  j["labeler"] = t.labeler;
  j["time"] = t.time;
  return j.dump();
}

std::vector<Triplet> read_preferences(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw PreferenceError(file.string() + ": cannot open");
  std::vector<Triplet> out;
  std::map<std::string, int> seen;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const bool no_newline = in.eof();
    const std::string where = file.string() + ":" + std::to_string(line_no);
    if (line.empty()) throw PreferenceError(where + ": empty line");
    ordered_json j;
    try {
      j = ordered_json::parse(line);
    } catch (const nlohmann::json::parse_error&) {
      throw PreferenceError(where + (no_newline ? ": partial last line (the file ends mid-record; "
                                                  "was a write interrupted?)"
                                                : ": not valid JSON"));
    }
    if (no_newline)
      throw PreferenceError(where + ": last line has no newline (was a write interrupted?)");
    if (!j.is_object()) throw PreferenceError(where + ": not a JSON object");
    Triplet t;
    try {
      t.anchor = j.at("anchor").get<std::string>();
      t.closer = j.at("closer").get<std::string>();
      t.farther = j.at("farther").get<std::string>();
    } catch (const nlohmann::json::exception&) {
      throw PreferenceError(where + ": needs string fields anchor, closer, farther");
    }
    t.source = j.value("source", "");
    t.labeler = j.value("labeler", "");
    t.time = j.value("time", "");
    if (!t.names_three_episodes())
      throw PreferenceError(where + ": a triplet must name three different episodes");
    const auto [it, fresh] = seen.emplace(key_of(t), line_no);
    if (!fresh)
      throw PreferenceError(where + ": duplicate of the triplet on line " +
                            std::to_string(it->second));
    out.push_back(std::move(t));
  }
  if (out.empty()) throw PreferenceError(file.string() + ": no triplets (empty file)");
  return out;
}

std::optional<std::pair<std::size_t, std::string>> first_missing_episode(const std::vector<Triplet>& triplets,
                                                                         const data::Manifest& manifest) {
  for (std::size_t i = 0; i < triplets.size(); ++i)
    for (const std::string* id : {&triplets[i].anchor, &triplets[i].closer, &triplets[i].farther})
      if (manifest.find(*id) == nullptr) return std::make_pair(i, *id);
  return std::nullopt;
}

void check_against(const std::vector<Triplet>& triplets, const data::Manifest& manifest,
                   const fs::path& file) {
  if (const auto missing = first_missing_episode(triplets, manifest))
    throw PreferenceError(file.string() + ":" + std::to_string(missing->first + 1) + ": episode '" +
                          missing->second + "' is not in the dataset");
}

void write_preferences(const fs::path& file, const std::vector<Triplet>& triplets, bool append) {
  std::string bytes;
  for (const auto& t : triplets) bytes += to_json_line(t) + "\n";
  if (fs::exists(file)) {
    if (!append)
      throw PreferenceError(file.string() +
                            ": already exists; nothing was written (use --append to add to it)");
    read_preferences(file);  // refuse to append to a damaged file
    std::ofstream out(file, std::ios::binary | std::ios::app);
    out << bytes;
    out.flush();
    if (!out) throw PreferenceError(file.string() + ": append failed");
    return;
  }
  io::write_file_atomic(file, bytes);
}

std::vector<Triplet> simulate_human(const data::Manifest& manifest,
                                    const SimulatedHumanOptions& o) {
  std::vector<const data::EpisodeEntry*> pool;
  for (const auto& e : manifest.episodes) {
    if (!o.include_heldout && e.split == "heldout") continue;
    if (o.exclude.count(e.id)) continue;
    if (!std::isfinite(e.gt_return))
      throw PreferenceError("episode " + e.id + " has no GT return; the simulated human needs one");
    pool.push_back(&e);
  }
  if (pool.size() < 3)
    throw PreferenceError("only " + std::to_string(pool.size()) +
                          " episodes are eligible; a triplet needs 3");
  const double n = static_cast<double>(pool.size());
  const double possible = n * (n - 1) * (n - 2) / 6.0;
  if (o.triplets < 1 || o.triplets > possible)
    throw PreferenceError("cannot draw " + std::to_string(o.triplets) + " distinct triplets from " +
                          std::to_string(pool.size()) + " episodes");
  Rng rng(o.seed);
  std::vector<Triplet> out;
  std::set<std::string> seen;
  const std::string labeler =
      std::isinf(o.beta) ? "gt-rational" : "gt-boltzmann(beta=" + std::to_string(o.beta) + ")";
  while (static_cast<int>(out.size()) < o.triplets) {
    std::size_t idx[3];
    idx[0] = rng.below(pool.size());
    do idx[1] = rng.below(pool.size()); while (idx[1] == idx[0]);
    do idx[2] = rng.below(pool.size()); while (idx[2] == idx[0] || idx[2] == idx[1]);
    std::vector<const data::EpisodeEntry*> three = {pool[idx[0]], pool[idx[1]], pool[idx[2]]};
    // Rank best first. Ties in return are broken by id so the result does not depend on order.
    auto better = [](const data::EpisodeEntry* a, const data::EpisodeEntry* b) {
      return a->gt_return > b->gt_return || (a->gt_return == b->gt_return && a->id < b->id);
    };
    std::sort(three.begin(), three.end(), better);
    if (!std::isinf(o.beta)) {
      // Plackett-Luce: pick the best with probability proportional to exp(beta * return),
      // then the better of the remaining two the same way.
      std::vector<const data::EpisodeEntry*> ranked;
      while (!three.empty()) {
        const double top = three.front()->gt_return;
        std::vector<double> w;
        double total = 0;
        for (const auto* e : three) total += w.emplace_back(std::exp(o.beta * (e->gt_return - top)));
        double u = rng.uniform() * total;
        std::size_t pick = three.size() - 1;
        for (std::size_t i = 0; i < w.size(); ++i) {
          if (u < w[i]) {
            pick = i;
            break;
          }
          u -= w[i];
        }
        ranked.push_back(three[pick]);
        three.erase(three.begin() + static_cast<std::ptrdiff_t>(pick));
      }
      three = ranked;
    }
    Triplet t{three[0]->id, three[1]->id, three[2]->id, "simulated", labeler, o.time};
    if (!seen.insert(key_of(t)).second) continue;
    out.push_back(std::move(t));
  }
  return out;
}

std::string utc_now_iso8601() {
  std::time_t now = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) now = std::strtoll(epoch, nullptr, 10);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace rapl::prefs
