// Writing user-visible files and folders: a failed write leaves the user's data as it was and no
// temporary file behind; a successful one replaces it whole.
#include "trainer/io/atomic_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"

namespace rapl::io {
namespace {
namespace fs = std::filesystem;
using testing_support::read_file;
using testing_support::TempDir;

// Every entry of `dir`, so a test can see that nothing (no temporary sibling) was left over.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(AtomicFile, WritesTheBytesAndLeavesNoTemporaryFile) {
  TempDir tmp;
  write_file_atomic(tmp / "model.pt", std::string("first\0version", 13));
  EXPECT_EQ(read_file(tmp / "model.pt"), std::string("first\0version", 13));
  write_file_atomic(tmp / "model.pt", "second");  // replaces the whole file
  EXPECT_EQ(read_file(tmp / "model.pt"), "second");
  EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"model.pt"});
}

TEST(AtomicFile, AFailedWriteNamesTheFileAndLeavesTheTargetAsItWas) {
  TempDir tmp;
  // The target is a folder of the user's: the rename over it fails after the bytes were written.
  fs::create_directories(tmp / "report" / "keep");
  std::ofstream(tmp / "report" / "keep" / "data.txt") << "user data";
  try {
    write_file_atomic(tmp / "report", "bytes");
    FAIL() << "expected the rename over a folder to fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((tmp / "report").string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(tmp / "report" / "keep" / "data.txt"), "user data");
  EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"report"});
  // A folder that does not exist: nothing is created.
  EXPECT_THROW(write_file_atomic(tmp / "missing" / "m.pt", "bytes"), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp / "missing"));
}

TEST(AtomicFile, TemporarySiblingsAreHiddenUniqueAndKeepTheExtension) {
  const fs::path a = temp_sibling("out/plot.png"), b = temp_sibling("out/plot.png");
  EXPECT_NE(a, b);
  EXPECT_EQ(a.parent_path(), fs::path("out"));
  EXPECT_EQ(a.extension(), ".png");
  EXPECT_EQ(a.filename().string().rfind(".plot.png.tmp-", 0), 0u) << a;
}

TEST(AtomicFolder, AnExistingFolderIsReplacedOnlyWhenAsked) {
  TempDir tmp;
  fs::create_directories(tmp / "report");
  std::ofstream(tmp / "report" / "old.md") << "old";
  fs::create_directories(tmp / "new");
  std::ofstream(tmp / "new" / "report.md") << "new";
  try {
    commit_directory(tmp / "new", tmp / "report", false);
    FAIL() << "expected an existing folder to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nothing was overwritten"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(tmp / "report" / "old.md"), "old");
  EXPECT_TRUE(fs::exists(tmp / "new" / "report.md"));  // the caller's temporary folder is still there
  commit_directory(tmp / "new", tmp / "report", true);
  EXPECT_EQ(read_file(tmp / "report" / "report.md"), "new");
  EXPECT_FALSE(fs::exists(tmp / "report" / "old.md"));
  EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"report"});  // the old folder moved aside is gone
}

TEST(AtomicFolder, TempGuardRemovesUnlessReleased) {
  TempDir tmp;
  fs::create_directories(tmp / "a" / "inner");
  fs::create_directories(tmp / "b");
  { TempGuard g(tmp / "a"); }
  {
    TempGuard g(tmp / "b");
    g.release();
  }
  EXPECT_FALSE(fs::exists(tmp / "a"));
  EXPECT_TRUE(fs::exists(tmp / "b"));
}

}  // namespace
}  // namespace rapl::io
