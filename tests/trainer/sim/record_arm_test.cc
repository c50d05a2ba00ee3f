// `rapl sim record --world arm` end to end on a tiny dataset: valid, byte-identical per seed,
// held-out episodes, bad options refused before anything is written.
#include "trainer/sim/record_arm.h"

#include <gtest/gtest.h>

#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "trainer/data/dataset.h"

namespace rapl::sim {
namespace {
namespace fs = std::filesystem;
using testing_support::read_file;
using testing_support::TempDir;

RecordOptions tiny(const fs::path& out, const std::string& robot) {
  RecordOptions o;
  o.world = "arm";
  o.task = "group";
  o.embodiment = robot;
  o.episodes = 3;
  o.heldout = 1;
  o.length = 12;
  o.image_size = 64;
  o.candidate_factor = 2;
  o.seed = 11;
  o.out = out;
  o.progress = false;
  return o;
}

TEST(RecordArm, WritesAValidDeterministicDataset) {
  TempDir tmp;
  ASSERT_EQ(record(tiny(tmp / "a", "iiwa")), 3);
  const std::vector<data::Problem> problems = data::check_dataset(tmp / "a");
  for (const auto& p : problems) ADD_FAILURE() << p.where << ": " << p.what;
  const data::Manifest m = data::read_manifest(tmp / "a");
  EXPECT_EQ(m.world, "arm");
  EXPECT_EQ(m.task, "group");
  EXPECT_EQ(m.embodiment, "iiwa");
  EXPECT_EQ(m.width, 64);
  EXPECT_EQ(m.fps, 10);
  EXPECT_EQ(m.state_names.size(), 18u);
  ASSERT_EQ(m.episodes.size(), 3u);
  int heldout = 0;
  for (const auto& e : m.episodes) {
    EXPECT_EQ(e.length, 12);
    heldout += e.split == "heldout";
  }
  EXPECT_EQ(heldout, 1);
  // Same options, same bytes.
  record(tiny(tmp / "b", "iiwa"));
  for (const auto& entry : fs::recursive_directory_iterator(tmp / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), tmp / "a");
    EXPECT_EQ(read_file(entry.path()), read_file(tmp / "b" / rel)) << rel;
  }
}

TEST(RecordArm, BadOptionsAreRefusedBeforeWriting) {
  TempDir tmp;
  RecordOptions o = tiny(tmp / "x", "ur5");
  try {
    record(o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valid: panda, iiwa"), std::string::npos) << e.what();
  }
  o = tiny(tmp / "x", "panda");
  o.task = "avoid";
  EXPECT_THROW(record(o), std::invalid_argument);
  o = tiny(tmp / "x", "panda");
  o.image_size = 300;
  EXPECT_THROW(record(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(tmp / "x"));
}

}  // namespace
}  // namespace rapl::sim
