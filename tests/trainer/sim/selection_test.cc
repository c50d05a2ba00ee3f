// Candidate selection: uniform over the return range, top-k, held-out spread.
#include "trainer/sim/selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "shared/random/rng.h"

namespace rapl::sim {
namespace {

TEST(SelectUniform, FlattensASkewedDistribution) {
  // Candidates heavily skewed towards high returns: 90% in [-10, 0], 10% in [-100, -10].
  Rng rng(1);
  std::vector<double> returns;
  for (int i = 0; i < 2000; ++i)
    returns.push_back(rng.bernoulli(0.9) ? rng.uniform(-10, 0) : rng.uniform(-100, -10));
  const auto chosen = select_uniform(returns, 100);
  ASSERT_EQ(chosen.size(), 100u);
  EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
  // Each tenth of the range holds about a tenth of the chosen set.
  const double lo = *std::min_element(returns.begin(), returns.end());
  const double hi = *std::max_element(returns.begin(), returns.end());
  int bins[10] = {};
  for (auto i : chosen) bins[std::min(9, static_cast<int>((returns[i] - lo) / (hi - lo) * 10))]++;
  for (int b : bins) EXPECT_NEAR(b, 10, 2);
}

TEST(SelectUniform, TakesEverythingWhenAskedForAll) {
  const std::vector<double> r = {3, 1, 2};
  EXPECT_EQ(select_uniform(r, 3), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_THROW(select_uniform(r, 4), std::invalid_argument);
}

TEST(SelectTop, PicksTheHighestReturns) {
  const std::vector<double> r = {1, 5, 3, 5, 0};
  EXPECT_EQ(select_top(r, 2), (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(select_top(r, 3), (std::vector<std::size_t>{1, 2, 3}));
}

TEST(SpreadHeldout, CoversTheReturnRanking) {
  std::vector<double> r;
  for (int i = 0; i < 100; ++i) r.push_back(-i);  // episode i has rank 99 - i
  const auto held = spread_heldout(r, 10);
  EXPECT_EQ(std::count(held.begin(), held.end(), true), 10);
  // One held-out episode in each tenth of the ranking.
  for (int decile = 0; decile < 10; ++decile) {
    int n = 0;
    for (int i = decile * 10; i < decile * 10 + 10; ++i) n += held[i];
    EXPECT_EQ(n, 1) << "decile " << decile;
  }
  const auto none = spread_heldout(r, 0);
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
}

TEST(ReturnSpread, EvenReturnsFillEveryBin) {
  std::vector<double> r;
  for (int i = 9; i >= 0; --i) r.push_back(i);  // order does not matter
  const ReturnSpread s = return_spread(r);
  EXPECT_EQ(s.min, 0);
  EXPECT_EQ(s.max, 9);
  EXPECT_EQ(s.counts, std::vector<int>(10, 1));  // the maximum counts in the last bin
  EXPECT_DOUBLE_EQ(s.largest_share, 0.1);
  EXPECT_NEAR(s.ks_distance, 0.1, 1e-12);  // F_n jumps by 1/10 at each of 0, 1/9, ..., 1
}

TEST(ReturnSpread, ALumpShowsInTheLargestShareAndTheKsDistance) {
  const ReturnSpread s = return_spread({0, 0, 0, 0, 10}, 5);
  EXPECT_EQ(s.counts, (std::vector<int>{4, 0, 0, 0, 1}));
  EXPECT_DOUBLE_EQ(s.largest_share, 0.8);
  EXPECT_NEAR(s.ks_distance, 0.8, 1e-12);  // 4/5 of the returns at the bottom of the range
  const ReturnSpread flat = return_spread({2, 2, 2});
  EXPECT_EQ(flat.counts[0], 3);
  EXPECT_DOUBLE_EQ(flat.largest_share, 1.0);
  EXPECT_DOUBLE_EQ(flat.ks_distance, 1.0);
  EXPECT_THROW(return_spread({}), std::invalid_argument);
  EXPECT_THROW(return_spread({1, 2}, 0), std::invalid_argument);
  EXPECT_THROW(return_spread({1, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::sim
