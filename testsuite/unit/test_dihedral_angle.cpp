// The dihedral angle's atan2 (interactions/dihedral_geometry.hpp) against std::atan2: its fast
// path (|theta| <= pi/4, a truncated series after two half-angle steps) must agree to a few
// ulp, and every other quadrant must take std::atan2 exactly.

#include "interactions/dihedral_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace {

using cortexflow::interactions::dihedral_atan2;

TEST(DihedralAngle, FastPathAgreesWithStdAtan2ToAFewUlp) {
  // The truncation error of the series is below 1e-16 relative; rounding in the half-angle
  // steps and the series' sum adds a few ulp: 1e-15 relative is 4.5 ulp.
  constexpr int samples = 200001;
  for (int i = 0; i < samples; ++i) {
    const double theta = -std::numbers::pi / 4 + (std::numbers::pi / 2) * i / (samples - 1);
    // Sine and cosine need not come normalised (scaled by r), as from two unit normals.
    const double r = 1.0 + 1e-3 * std::sin(7.0 * theta);
    const double s = r * std::sin(theta);
    const double c = r * std::cos(theta);
    const double expected = std::atan2(s, c);
    EXPECT_NEAR(dihedral_atan2(s, c), expected, 1e-15 * std::abs(expected) + 1e-300)
        << "theta " << theta;
  }
  EXPECT_EQ(dihedral_atan2(0.0, 1.0), 0.0);
  EXPECT_EQ(dihedral_atan2(-1e-300, 1.0), std::atan2(-1e-300, 1.0));
}

TEST(DihedralAngle, LargeAnglesAreStdAtan2) {
  for (double theta : {0.8, 1.5, 2.0, 3.1, -0.8, -1.5, -2.5, -3.1}) {
    const double s = std::sin(theta);
    const double c = std::cos(theta);
    EXPECT_EQ(dihedral_atan2(s, c), std::atan2(s, c)) << "theta " << theta;
  }
  EXPECT_EQ(dihedral_atan2(1.0, -1.0), std::atan2(1.0, -1.0));
  EXPECT_EQ(dihedral_atan2(0.0, -1.0), std::numbers::pi);
}

TEST(DihedralAngle, BatchEqualsTheScalarFunctionForSmallAndLargeAngles) {
  std::vector<double> sine, cosine;
  for (int i = 0; i < 1000; ++i) {
    const double theta = -3.1 + 6.2 * i / 999.0; // every quadrant
    sine.push_back(std::sin(theta));
    cosine.push_back(std::cos(theta));
  }
  std::vector<double> theta(sine.size());
  cortexflow::interactions::dihedral_atan2(sine.data(), cosine.data(), theta.data(), theta.size());
  for (std::size_t e = 0; e < theta.size(); ++e) {
    EXPECT_EQ(theta[e], dihedral_atan2(sine[e], cosine[e])) << "edge " << e;
  }
}

} // namespace
