// The D3Q19 velocity set and its equilibrium: weights, isotropy, opposite pairs and the
// equilibrium moments (Krueger et al. 2017, section 3.4.7: moments up to 4th order).

#include "lb/d3q19.hpp"
#include "lb/equilibrium.hpp"

#include <gtest/gtest.h>

#include <array>

namespace {

using namespace cortexflow::lb;

constexpr double tolerance = 1e-15; // exact rational sums in double: round-off only

double delta(int a, int b) {
  return a == b ? 1.0 : 0.0;
}

TEST(D3Q19, WeightsSumToOne) {
  double sum = 0.0;
  for (double w : d3q19::w) {
    sum += w;
  }
  EXPECT_NEAR(sum, 1.0, tolerance);
}

TEST(D3Q19, OppositeDirections) {
  for (int i = 0; i < d3q19::q; ++i) {
    const int o = d3q19::opposite(i);
    EXPECT_EQ(d3q19::opposite(o), i);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(d3q19::c[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)],
                -d3q19::c[static_cast<std::size_t>(o)][static_cast<std::size_t>(a)]);
    }
    EXPECT_DOUBLE_EQ(d3q19::w[static_cast<std::size_t>(i)], d3q19::w[static_cast<std::size_t>(o)]);
  }
}

TEST(D3Q19, OddMomentsVanishAndEvenMomentsAreIsotropic) {
  const double cs2 = d3q19::cs2;
  for (int a = 0; a < 3; ++a) {
    double first = 0.0;
    for (int i = 0; i < d3q19::q; ++i) {
      first += d3q19::w[static_cast<std::size_t>(i)] *
               d3q19::c[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)];
    }
    EXPECT_NEAR(first, 0.0, tolerance);
    for (int b = 0; b < 3; ++b) {
      double second = 0.0;
      for (int i = 0; i < d3q19::q; ++i) {
        const auto& c = d3q19::c[static_cast<std::size_t>(i)];
        second += d3q19::w[static_cast<std::size_t>(i)] * c[static_cast<std::size_t>(a)] *
                  c[static_cast<std::size_t>(b)];
      }
      EXPECT_NEAR(second, cs2 * delta(a, b), tolerance) << a << b;
      for (int g = 0; g < 3; ++g) {
        double third = 0.0;
        for (int d = 0; d < 3; ++d) {
          double fourth = 0.0;
          for (int i = 0; i < d3q19::q; ++i) {
            const auto& c = d3q19::c[static_cast<std::size_t>(i)];
            const double w = d3q19::w[static_cast<std::size_t>(i)];
            fourth += w * c[static_cast<std::size_t>(a)] * c[static_cast<std::size_t>(b)] *
                      c[static_cast<std::size_t>(g)] * c[static_cast<std::size_t>(d)];
          }
          const double expected =
              cs2 * cs2 *
              (delta(a, b) * delta(g, d) + delta(a, g) * delta(b, d) + delta(a, d) * delta(b, g));
          EXPECT_NEAR(fourth, expected, tolerance) << a << b << g << d;
        }
        for (int i = 0; i < d3q19::q; ++i) {
          const auto& c = d3q19::c[static_cast<std::size_t>(i)];
          third += d3q19::w[static_cast<std::size_t>(i)] * c[static_cast<std::size_t>(a)] *
                   c[static_cast<std::size_t>(b)] * c[static_cast<std::size_t>(g)];
        }
        EXPECT_NEAR(third, 0.0, tolerance);
      }
    }
  }
}

TEST(D3Q19, EquilibriumMoments) {
  const double rho = 1.3;
  const std::array<double, 3> u = {0.05, -0.03, 0.02};
  const auto f = equilibrium(rho, u);
  double density = 0.0;
  std::array<double, 3> momentum{};
  std::array<std::array<double, 3>, 3> flux{};
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto& c = d3q19::c[i];
    density += f[i];
    for (std::size_t a = 0; a < 3; ++a) {
      momentum[a] += c[a] * f[i];
      for (std::size_t b = 0; b < 3; ++b) {
        flux[a][b] += c[a] * c[b] * f[i];
      }
    }
  }
  EXPECT_NEAR(density, rho, 1e-15);
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(momentum[a], rho * u[a], 1e-16);
    for (std::size_t b = 0; b < 3; ++b) {
      const double expected =
          rho * d3q19::cs2 * delta(static_cast<int>(a), static_cast<int>(b)) + rho * u[a] * u[b];
      EXPECT_NEAR(flux[a][b], expected, 1e-15) << a << b;
    }
  }
}

} // namespace
