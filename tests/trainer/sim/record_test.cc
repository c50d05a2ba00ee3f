// `rapl sim record` end to end on small datasets: byte-identical per seed, valid, uniform-ish.
#include "trainer/sim/record.h"

#include <gtest/gtest.h>

#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "trainer/data/dataset.h"

namespace rapl::sim {
namespace {
namespace fs = std::filesystem;
using testing_support::read_file;
using testing_support::TempDir;

RecordOptions small(const fs::path& out, std::uint64_t seed) {
  RecordOptions o;
  o.task = "group";
  o.embodiment = "gripper";
  o.episodes = 6;
  o.heldout = 2;
  o.length = 20;
  o.seed = seed;
  o.out = out;
  o.progress = false;
  return o;
}

TEST(Record, SameSeedGivesByteIdenticalDatasets) {
  TempDir tmp;
  record(small(tmp / "a", 7));
  record(small(tmp / "b", 7));
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(tmp / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), tmp / "a");
    EXPECT_EQ(read_file(entry.path()), read_file(tmp / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 1u + 2u * 6u);
}

TEST(Record, DifferentSeedsGiveDifferentData) {
  TempDir tmp;
  record(small(tmp / "a", 1));
  record(small(tmp / "b", 2));
  EXPECT_NE(read_file(tmp / "a/manifest.json"), read_file(tmp / "b/manifest.json"));
}

TEST(Record, WritesAValidDatasetWithHeldOutEpisodes) {
  TempDir tmp;
  record(small(tmp / "a", 3));
  EXPECT_TRUE(data::check_dataset(tmp / "a").empty());
  const data::Manifest m = data::read_manifest(tmp / "a");
  EXPECT_EQ(m.task, "group");
  EXPECT_EQ(m.embodiment, "gripper");
  EXPECT_EQ(m.state_names.size(), 9u);
  int heldout = 0;
  for (const auto& e : m.episodes) {
    heldout += e.split == "heldout";
    EXPECT_EQ(e.length, 20);
    EXPECT_FALSE(e.behaviour.empty());
  }
  EXPECT_EQ(heldout, 2);
}

TEST(Record, ExpertSetHoldsOnlyPreferredBehaviour) {
  TempDir tmp;
  RecordOptions o = small(tmp / "e", 4);
  o.expert = true;
  o.heldout = 0;
  record(o);
  const data::Manifest m = data::read_manifest(tmp / "e");
  EXPECT_EQ(m.kind, "expert");
  for (const auto& e : m.episodes) EXPECT_EQ(e.category, "preferred");
}

TEST(Record, BadOptionsFailBeforeWritingAnything) {
  TempDir tmp;
  RecordOptions o = small(tmp / "x", 1);
  o.embodiment = "tentacle";
  EXPECT_THROW(record(o), std::invalid_argument);
  o = small(tmp / "x", 1);
  o.heldout = 6;
  EXPECT_THROW(record(o), std::invalid_argument);
  o = small(tmp / "x", 1);
  o.world = "moon";
  EXPECT_THROW(record(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(tmp / "x"));
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

}  // namespace
}  // namespace rapl::sim
