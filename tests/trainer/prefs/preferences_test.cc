// Preference files and the simulated human.
#include "trainer/prefs/preferences.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "tests/support/temp_dir.h"

namespace rapl::prefs {
namespace {
namespace fs = std::filesystem;
using testing_support::TempDir;

// 20 episodes with returns -0, -1, ..., -19; the last 5 held out.
data::Manifest manifest() {
  data::Manifest m;
  for (int i = 0; i < 20; ++i) {
    data::EpisodeEntry e;
    e.id = "ep-" + std::to_string(100 + i);
    e.gt_return = -i;
    e.split = i >= 15 ? "heldout" : "train";
    m.episodes.push_back(e);
  }
  return m;
}

double ret(const data::Manifest& m, const std::string& id) { return m.find(id)->gt_return; }

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::string error_of(const fs::path& p) {
  try {
    read_preferences(p);
  } catch (const PreferenceError& e) {
    return e.what();
  }
  return "";
}

TEST(SimulatedHuman, RationalRankingPutsTheBestFirst) {
  const data::Manifest m = manifest();
  SimulatedHumanOptions o;
  o.triplets = 100;
  o.seed = 3;
  const auto ts = simulate_human(m, o);
  ASSERT_EQ(ts.size(), 100u);
  for (const auto& t : ts) {
    EXPECT_GT(ret(m, t.anchor), ret(m, t.closer));
    EXPECT_GT(ret(m, t.closer), ret(m, t.farther));
    EXPECT_EQ(t.labeler, "gt-rational");
    EXPECT_EQ(t.source, "simulated");
  }
}

TEST(SimulatedHuman, NeverShowsHeldOutOrExcludedEpisodes) {
  const data::Manifest m = manifest();
  SimulatedHumanOptions o;
  o.triplets = 200;
  o.exclude = {"ep-100", "ep-101"};
  for (const auto& t : simulate_human(m, o)) {
    for (const auto* id : {&t.anchor, &t.closer, &t.farther}) {
      EXPECT_EQ(m.find(*id)->split, "train") << *id;
      EXPECT_FALSE(o.exclude.count(*id)) << *id;
    }
  }
  o.include_heldout = true;
  bool saw_heldout = false;
  for (const auto& t : simulate_human(m, o)) saw_heldout |= m.find(t.farther)->split == "heldout";
  EXPECT_TRUE(saw_heldout);
}

TEST(SimulatedHuman, SamplesUniformlyWithoutRepeats) {
  const data::Manifest m = manifest();
  SimulatedHumanOptions o;
  o.triplets = 400;  // of C(15, 3) = 455 possible
  std::map<std::string, int> shown;
  std::set<std::string> keys;
  for (const auto& t : simulate_human(m, o)) {
    std::vector<std::string> ids = {t.anchor, t.closer, t.farther};
    std::sort(ids.begin(), ids.end());
    EXPECT_TRUE(keys.insert(ids[0] + ids[1] + ids[2]).second) << "repeated triplet";
    for (const auto& id : ids) shown[id]++;
  }
  EXPECT_EQ(shown.size(), 15u);
  for (const auto& [id, n] : shown) EXPECT_NEAR(n, 400 * 3 / 15.0, 12) << id;
  o.triplets = 456;
  EXPECT_THROW(simulate_human(m, o), PreferenceError);
}

TEST(SimulatedHuman, SeedDeterminesTheFile) {
  const data::Manifest m = manifest();
  SimulatedHumanOptions o;
  o.triplets = 30;
  o.seed = 9;
  const auto a = simulate_human(m, o), b = simulate_human(m, o);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(to_json_line(a[i]), to_json_line(b[i]));
  o.seed = 10;
  EXPECT_NE(to_json_line(simulate_human(m, o)[0]) + to_json_line(simulate_human(m, o)[1]),
            to_json_line(a[0]) + to_json_line(a[1]));
}

TEST(SimulatedHuman, BoltzmannNoiseMakesMistakesAtLowBeta) {
  const data::Manifest m = manifest();
  auto error_rate = [&](double beta) {
    SimulatedHumanOptions o;
    o.triplets = 400;
    o.beta = beta;
    int wrong = 0;
    for (const auto& t : simulate_human(m, o))
      wrong += !(ret(m, t.anchor) > ret(m, t.closer) && ret(m, t.closer) > ret(m, t.farther));
    return wrong / 400.0;
  };
  EXPECT_LT(error_rate(50.0), 0.01);
  // beta = 0 is a random ranking: 5 of the 6 orders are wrong.
  EXPECT_NEAR(error_rate(0.0), 5.0 / 6.0, 0.06);
  const double mid = error_rate(0.3);
  EXPECT_GT(mid, 0.05);
  EXPECT_LT(mid, 0.75);
}

TEST(SimulatedHuman, NeedsGroundTruthAndEnoughEpisodes) {
  data::Manifest m = manifest();
  m.episodes[0].gt_return = std::nan("");
  EXPECT_THROW(simulate_human(m, {}), PreferenceError);
  data::Manifest tiny = manifest();
  tiny.episodes.resize(2);
  EXPECT_THROW(simulate_human(tiny, {}), PreferenceError);
}

TEST(PreferenceFile, WriteReadRoundTrip) {
  TempDir tmp;
  SimulatedHumanOptions o;
  o.triplets = 10;
  o.time = "2026-12-14T20:00:00Z";
  const auto ts = simulate_human(manifest(), o);
  write_preferences(tmp / "p.jsonl", ts, false);
  const auto back = read_preferences(tmp / "p.jsonl");
  ASSERT_EQ(back.size(), ts.size());
  for (std::size_t i = 0; i < ts.size(); ++i) EXPECT_EQ(to_json_line(back[i]), to_json_line(ts[i]));
  EXPECT_EQ(to_json_line(ts[0]).find("{\"anchor\":"), 0u);
  check_against(back, manifest(), tmp / "p.jsonl");
}

TEST(PreferenceFile, RefusesToOverwriteAndAppendsOnlyToAValidFile) {
  TempDir tmp;
  SimulatedHumanOptions o;
  o.triplets = 5;
  const auto ts = simulate_human(manifest(), o);
  write_preferences(tmp / "p.jsonl", ts, false);
  EXPECT_THROW(write_preferences(tmp / "p.jsonl", ts, false), PreferenceError);
  o.seed = 1;
  write_preferences(tmp / "p.jsonl", simulate_human(manifest(), o), true);
  // (the second batch may repeat a triplet of the first; only the count matters here)
  std::ifstream in(tmp / "p.jsonl");
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(in), {}, '\n'), 10);
  write_text(tmp / "bad.jsonl", "{\"anchor\":\"a\",\"closer\":\"b\",\"farther\":\"c\"}\n{\"anc");
  EXPECT_THROW(write_preferences(tmp / "bad.jsonl", ts, true), PreferenceError);
  std::ifstream bad(tmp / "bad.jsonl");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(bad), {}),
            "{\"anchor\":\"a\",\"closer\":\"b\",\"farther\":\"c\"}\n{\"anc")
      << "a damaged file is left as it was";
}

TEST(PreferenceFile, ErrorsNameTheLine) {
  TempDir tmp;
  const std::string good = "{\"anchor\":\"a\",\"closer\":\"b\",\"farther\":\"c\"}\n";
  const fs::path p = tmp / "p.jsonl";
  write_text(p, good + "{not json}\n");
  EXPECT_NE(error_of(p).find("p.jsonl:2: not valid JSON"), std::string::npos) << error_of(p);
  write_text(p, good + "{\"anchor\":\"a\",\"clo");
  EXPECT_NE(error_of(p).find(":2: partial last line"), std::string::npos) << error_of(p);
  write_text(p, good + "{\"anchor\":\"a\",\"closer\":\"b\"}\n");
  EXPECT_NE(error_of(p).find(":2: needs string fields"), std::string::npos) << error_of(p);
  for (const char* self : {"{\"anchor\":\"a\",\"closer\":\"a\",\"farther\":\"c\"}\n",
                           "{\"anchor\":\"a\",\"closer\":\"b\",\"farther\":\"b\"}\n",
                           "{\"anchor\":\"c\",\"closer\":\"b\",\"farther\":\"c\"}\n"}) {
    write_text(p, good + self);
    EXPECT_NE(error_of(p).find(":2: a triplet must name three different"), std::string::npos) << self;
  }
  write_text(p, good + "{\"anchor\":\"c\",\"closer\":\"a\",\"farther\":\"b\"}\n");
  EXPECT_NE(error_of(p).find(":2: duplicate of the triplet on line 1"), std::string::npos);
  write_text(p, "");
  EXPECT_NE(error_of(p).find("no triplets (empty file)"), std::string::npos);
  write_text(p, good + "\n");
  EXPECT_NE(error_of(p).find(":2: empty line"), std::string::npos);
  EXPECT_NE(error_of(tmp / "none.jsonl").find("cannot open"), std::string::npos);
}

TEST(PreferenceFile, CheckAgainstNamesTheMissingEpisode) {
  TempDir tmp;
  const std::vector<Triplet> ts = {{"ep-100", "ep-101", "ep-102", "human", "me", ""},
                                   {"ep-100", "ep-999", "ep-102", "human", "me", ""}};
  try {
    check_against(ts, manifest(), tmp / "p.jsonl");
    FAIL();
  } catch (const PreferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("p.jsonl:2: episode 'ep-999' is not in the dataset"),
              std::string::npos)
        << e.what();
  }
}

TEST(Triplets, DistinctEpisodesInOrderOfFirstAppearance) {
  const std::vector<Triplet> ts = {{"ep-105", "ep-101", "ep-102", "human", "me", ""},
                                   {"ep-101", "ep-107", "ep-105", "human", "me", ""},
                                   {"ep-103", "ep-102", "ep-107", "human", "me", ""}};
  EXPECT_EQ(distinct_episodes(ts),
            (std::vector<std::string>{"ep-105", "ep-101", "ep-102", "ep-107", "ep-103"}));
  EXPECT_TRUE(distinct_episodes({}).empty());
}

}  // namespace
}  // namespace rapl::prefs
