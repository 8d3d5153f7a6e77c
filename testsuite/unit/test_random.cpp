// Counter-based Philox draws: reproducible for the same key and counter, different otherwise,
// uniform on (0, 1).

#include "lb/thermal_noise.hpp"
#include "utils/philox.hpp"
#include "utils/random.hpp"

#include <gtest/gtest.h>

#include <vector>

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

namespace {

TEST(Random, VectorizablePhiloxEqualsRandom123) {
  using Generator = r123::Philox4x32;
  std::uint32_t state = 12345;
  auto next = [&state] {
    state = state * 1664525U + 1013904223U;
    return state;
  };
  for (int trial = 0; trial < 1000; ++trial) {
    const cortexflow::PhiloxCounter c{next(), next(), next(), next()};
    const std::uint32_t k0 = next();
    const std::uint32_t k1 = next();
    const auto ours = cortexflow::philox4x32_10(c, k0, k1);
    const Generator::ctr_type counter = {{c.c0, c.c1, c.c2, c.c3}};
    const Generator::key_type key = {{k0, k1}};
    const auto reference = Generator()(counter, key);
    for (std::size_t i = 0; i < 4; ++i) {
      ASSERT_EQ(ours[i], reference[i]) << trial;
    }
  }
}

TEST(Random, UnitVarianceUniform) {
  double sum = 0.0;
  double sum_sq = 0.0;
  const int draws = 200000;
  for (int n = 0; n < draws; ++n) {
    for (std::uint32_t r :
         cortexflow::philox4x32_10({static_cast<std::uint32_t>(n), 1, 2, 3}, 9, 8)) {
      const double u = cortexflow::unit_variance_uniform<double>(r);
      sum += u;
      sum_sq += u * u;
    }
  }
  const double count = 4.0 * draws;
  // Standard errors: mean 1/sqrt(8e5) = 1.1e-3, variance sqrt(0.8/8e5) = 1e-3; 5 sigma.
  EXPECT_NEAR(sum / count, 0.0, 5.6e-3);
  EXPECT_NEAR(sum_sq / count, 1.0, 5e-3);
}

} // namespace

namespace {

TEST(Random, RowNoiseEqualsTheReferenceDraws) {
  // The row generator (16 lanes at a time where the CPU has AVX-512) must give exactly the
  // draws of the scalar Philox for (node, step, block): rows of any length and start.
  cortexflow::lb::ThermalInput thermal;
  thermal.seed = 0x123456789ABCULL;
  thermal.step = 77;
  const int stride = 53;
  std::vector<double> noise(16 * stride, 0.0);
  const std::int64_t row_start = (std::int64_t{1} << 32) - 20; // crosses 2^32 inside the row
  cortexflow::lb::fill_row_noise(noise.data(), stride, row_start, 3, 50, thermal);
  for (int z = 3; z < 50; ++z) {
    const auto node = static_cast<std::uint64_t>(row_start + z);
    for (std::uint32_t block = 0; block < 4; ++block) {
      const auto r = cortexflow::philox4x32_10(
          {static_cast<std::uint32_t>(node), static_cast<std::uint32_t>(node >> 32U), 77, block},
          static_cast<std::uint32_t>(thermal.seed),
          static_cast<std::uint32_t>(thermal.seed >> 32U));
      for (std::uint32_t j = 0; j < 4; ++j) {
        ASSERT_DOUBLE_EQ(noise[(4 * block + j) * stride + static_cast<std::uint32_t>(z)],
                         cortexflow::unit_variance_uniform<double>(r[j]))
            << z << " " << block << " " << j;
      }
    }
  }
}

} // namespace
