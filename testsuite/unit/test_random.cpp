// Counter-based Philox draws: reproducible for the same key and counter, different otherwise,
// uniform on (0, 1).

#include "utils/random.hpp"

#include <gtest/gtest.h>

namespace {

using cortexflow::philox_uniform4;

TEST(Random, SameCounterSameNumbers) {
  EXPECT_EQ(philox_uniform4(42, 1, 2, 3, 4, 5), philox_uniform4(42, 1, 2, 3, 4, 5));
  EXPECT_NE(philox_uniform4(42, 1, 2, 3, 4, 5), philox_uniform4(43, 1, 2, 3, 4, 5));
  EXPECT_NE(philox_uniform4(42, 1, 2, 3, 4, 5), philox_uniform4(42, 1, 2, 3, 4, 6));
}

TEST(Random, UniformMeanAndVariance) {
  const int draws = 100000;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int n = 0; n < draws; ++n) {
    for (double u : philox_uniform4(7, 0, static_cast<std::uint32_t>(n), 0, 0, 0)) {
      ASSERT_GT(u, 0.0);
      ASSERT_LT(u, 1.0);
      sum += u;
      sum_sq += u * u;
    }
  }
  const double count = 4.0 * draws;
  const double mean = sum / count;
  const double variance = sum_sq / count - mean * mean;
  // Standard error of the mean: sqrt(1/12 / 4e5) = 4.6e-4; 5 sigma.
  EXPECT_NEAR(mean, 0.5, 2.3e-3);
  EXPECT_NEAR(variance, 1.0 / 12.0, 2e-3);
}

} // namespace
