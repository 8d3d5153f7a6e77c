// Counter-based Philox draws: reproducible for the same key and counter, different otherwise,
// equal to Random123's, of zero mean and unit variance after the mapping the noise uses.

#include "lb/thermal_noise.hpp"
#include "utils/philox.hpp"

#include <Random123/philox.h>
#include <gtest/gtest.h>

#include <vector>

namespace {

TEST(Random, SameCounterSameNumbers) {
  using cortexflow::philox4x32_10;
  EXPECT_EQ(philox4x32_10({1, 2, 3, 4}, 42, 0), philox4x32_10({1, 2, 3, 4}, 42, 0));
  EXPECT_NE(philox4x32_10({1, 2, 3, 4}, 42, 0), philox4x32_10({1, 2, 3, 4}, 43, 0));
  EXPECT_NE(philox4x32_10({1, 2, 3, 4}, 42, 0), philox4x32_10({1, 2, 3, 5}, 42, 0));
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
