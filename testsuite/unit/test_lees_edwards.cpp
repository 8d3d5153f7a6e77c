// The sheared images of Lees-Edwards boundary conditions (geometry/lees_edwards.hpp): folding a
// point into the primary box and the sheared minimum image agree with a search over the
// images; the protocols' offsets and velocities; the box refuses axes that are not periodic.

#include "geometry/box.hpp"
#include "geometry/lees_edwards.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using namespace cortexflow;

geometry::ShearedImages images(double offset) {
  geometry::ShearedImages s;
  s.shear_direction = 0;
  s.normal = 1;
  s.offset = offset;
  return s;
}

TEST(LeesEdwards, FoldPutsAPointInThePrimaryBoxOfItsImage) {
  const std::array<double, 3> period = {10.0, 8.0, 6.0};
  const auto s = images(3.7);
  std::array<double, 3> x = {4.0, 8.0 * 2 + 1.5, 2.0}; // two images up
  const int image = s.fold(x, period);
  EXPECT_EQ(image, 2);
  EXPECT_NEAR(x[0], std::fmod(4.0 - 2 * 3.7 + 10.0, 10.0), 1e-14);
  EXPECT_NEAR(x[1], 1.5, 1e-14);
  EXPECT_EQ(x[2], 2.0); // the third axis is left as it is
  std::array<double, 3> below = {1.0, -0.5, 0.0};
  EXPECT_EQ(s.fold(below, period), -1);
  EXPECT_NEAR(below[0], 1.0 + 3.7, 1e-14);
  EXPECT_NEAR(below[1], 7.5, 1e-14);
}

TEST(LeesEdwards, MinimumImageIsTheNearestOfTheSlidImages) {
  const std::array<double, 3> period = {10.0, 8.0, 6.0};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const auto s = images(40.0 * unit(rng) - 20.0);
    const std::array<double, 3> a = {10 * unit(rng), 8 * unit(rng), 6 * unit(rng)};
    const std::array<double, 3> b = {10 * unit(rng), 8 * unit(rng), 6 * unit(rng)};
    std::array<double, 3> d = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    s.minimum_image(d, period);
    // Every image of b: k boxes along y shifts x by k offset, then any whole periods.
    double best = INFINITY;
    for (int k = -2; k <= 2; ++k) {
      for (int i = -6; i <= 6; ++i) {
        for (int j = -1; j <= 1; ++j) {
          const double dx = a[0] - (b[0] + k * s.offset + i * period[0]);
          const double dy = a[1] - (b[1] + k * period[1]);
          const double dz = a[2] - (b[2] + j * period[2]);
          best = std::min(best, dx * dx + dy * dy + dz * dz);
        }
      }
    }
    // The nearest image along y first, then x: a pair closer than half a box (as every pair
    // the repulsion's cutoff admits) is that close only through the image nearest along y,
    // so then the distance is the smallest over all images.
    if (best < 0.25 * period[1] * period[1]) {
      EXPECT_NEAR(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], best, 1e-9);
    }
  }
}

TEST(LeesEdwards, Protocols) {
  geometry::LeesEdwardsProtocol linear;
  linear.kind = geometry::LeesEdwardsProtocol::Kind::linear;
  linear.initial_offset = 1.0;
  linear.shear_velocity = 0.5;
  linear.time_0 = 2.0;
  EXPECT_DOUBLE_EQ(linear.offset(6.0), 3.0);
  EXPECT_DOUBLE_EQ(linear.velocity(6.0), 0.5);
  geometry::LeesEdwardsProtocol oscillatory;
  oscillatory.kind = geometry::LeesEdwardsProtocol::Kind::oscillatory;
  oscillatory.amplitude = 2.0;
  oscillatory.omega = 0.25;
  EXPECT_DOUBLE_EQ(oscillatory.offset(4.0), 2.0 * std::sin(1.0));
  EXPECT_DOUBLE_EQ(oscillatory.velocity(4.0), 0.5 * std::cos(1.0));
  oscillatory.omega = -1.0;
  EXPECT_THROW(oscillatory.validate(), ParameterError);
}

TEST(LeesEdwards, BoxRefusesAxesThatAreNotPeriodic) {
  geometry::Box box({10.0, 8.0, 6.0}, {true, false, true});
  EXPECT_THROW(box.set_sheared_images(images(1.0)), ParameterError);
  auto same = images(1.0);
  same.normal = 0;
  EXPECT_THROW(box.set_sheared_images(same), ParameterError);
  auto xz = images(1.0);
  xz.normal = 2;
  box.set_sheared_images(xz);
  EXPECT_TRUE(box.sheared_images().active());
}

} // namespace
