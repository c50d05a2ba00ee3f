#include "trainer/cli/progress.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <string>

namespace rapl::cli {
namespace {

// CaptureStderr redirects stderr to a file before the Progress reads isatty, so each line is
// printed plainly (the terminal form, "\r\033[K" before the line, is not covered here).
std::string reported(std::size_t done, std::size_t total, const std::string& text) {
  testing::internal::CaptureStderr();
  Progress bar("eval", total, "triplets");
  bar.report(done, text);
  return testing::internal::GetCapturedStderr();
}

TEST(Progress, ReportKeepsTheTextAndAddsCountsRateAndEta) {
  ::unsetenv("RAPL_QUIET");
  const std::string line = reported(300, 1500, "eval  150 triplets, seed 2/10: rapl rho 0.418");
  EXPECT_TRUE(std::regex_match(line, std::regex(R"(eval  150 triplets, seed 2/10: rapl rho 0\.418  )"
                                                R"(\(300/1500 triplets, [0-9]+s, [0-9.]+/s, ETA [0-9]+s\)\n)")))
      << line;
}

TEST(Progress, ReportOfTheLastItemHasNoTimeLeft) {
  ::unsetenv("RAPL_QUIET");
  const std::string line = reported(1500, 1500, "done");
  EXPECT_NE(line.find("(1500/1500 triplets, "), std::string::npos) << line;
  EXPECT_NE(line.find(", ETA 0s)\n"), std::string::npos) << line;
}

TEST(Progress, ReportBeforeAnythingIsDoneClaimsNoEta) {
  ::unsetenv("RAPL_QUIET");
  EXPECT_NE(reported(0, 10, "start").find("(0/10 triplets, 0s, 0.0/s, ETA 0s)"), std::string::npos);
}

TEST(Progress, QuietPrintsNothing) {
  ::setenv("RAPL_QUIET", "1", 1);
  EXPECT_EQ(reported(3, 10, "a result"), "");
  testing::internal::CaptureStderr();
  {
    Progress bar("features", 4, "episodes");
    bar.update(2);
    bar.finish();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ::unsetenv("RAPL_QUIET");
}

TEST(Progress, FinishPrintsTheTotal) {
  ::unsetenv("RAPL_QUIET");
  testing::internal::CaptureStderr();
  Progress bar("features", 4, "episodes");
  bar.finish();
  const std::string line = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(std::regex_match(line, std::regex(R"(features  4 episodes in [0-9.]+s \([0-9.]+/s\)\n)"))) << line;
}

}  // namespace
}  // namespace rapl::cli
