#include "shared/stats/similarity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rapl::stats {
namespace {

TEST(CosineSimilarity, HandComputedValuesAndEdgeCases) {
  const std::vector<float> a{1, 2, 2}, b{2, 4, 4}, c{-1, -2, -2}, d{2, -1, 0}, z{0, 0, 0};
  EXPECT_NEAR(cosine_similarity(std::span<const float>(a), std::span<const float>(b)), 1.0, 1e-12);
  EXPECT_NEAR(cosine_similarity(std::span<const float>(a), std::span<const float>(c)), -1.0, 1e-12);
  EXPECT_NEAR(cosine_similarity(std::span<const float>(a), std::span<const float>(d)), 0.0, 1e-12);
  const std::vector<float> e{1, 0}, f{1, 1};
  EXPECT_NEAR(cosine_similarity(std::span<const float>(e), std::span<const float>(f)), 1 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(cosine_similarity(std::span<const float>(z), std::span<const float>(z)), 1.0);
  EXPECT_EQ(cosine_similarity(std::span<const float>(a), std::span<const float>(z)), 0.0);
  EXPECT_TRUE(std::isnan(cosine_similarity(std::span<const float>(a), std::span<const float>(e))));
  const std::vector<double> bd{2, 4, 4.5};
  EXPECT_NEAR(cosine_similarity(std::span<const float>(a), std::span<const double>(bd)),
              (2 + 8 + 9) / (3 * std::sqrt(4 + 16 + 20.25)), 1e-12);
}

}  // namespace
}  // namespace rapl::stats
