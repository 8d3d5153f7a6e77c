// Uniaxial stretch of a flat two-triangle patch with free lateral edges (tau2 = 0) against the
// exact Neo-Hookean and Skalak curves of physics-reference.md section 2.1. This pins the
// modulus convention: the parameter is the small-strain shear modulus G_s.

#include "interactions/strain_energy.hpp"
#include "interactions/triangle_elasticity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace {

using namespace cortexflow::interactions;
using cortexflow::membrane::TriangleEdges;

/// A unit square (0,0) (1,0) (1,1) (0,1) in the xy plane, triangles (0,1,2) and (0,2,3),
/// stretched to lambda1 x lambda2. Returns the Cauchy tensions (force per current length on
/// the edges x = lambda1 and y = lambda2, from the nodal forces).
template <class Law> std::array<double, 2> patch_tensions(const Law& law, double l1, double l2) {
  const std::array<std::array<double, 2>, 4> reference = {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
  const std::array<std::array<int, 3>, 2> triangles = {{{0, 1, 2}, {0, 2, 3}}};
  std::array<std::array<double, 3>, 4> force{};
  for (const auto& t : triangles) {
    auto edges = [&](double sx, double sy) {
      const auto& p0 = reference[static_cast<std::size_t>(t[0])];
      const auto& p1 = reference[static_cast<std::size_t>(t[1])];
      const auto& p2 = reference[static_cast<std::size_t>(t[2])];
      return TriangleEdges{sx * (p1[0] - p0[0]), sy * (p1[1] - p0[1]), 0.0,
                           sx * (p2[0] - p0[0]), sy * (p2[1] - p0[1]), 0.0};
    };
    const TriangleReference r = triangle_reference(edges(1.0, 1.0));
    std::array<double, 3> ga{};
    std::array<double, 3> gb{};
    static_cast<void>(triangle_energy(law, r, edges(l1, l2), &ga, &gb));
    for (std::size_t a = 0; a < 3; ++a) {
      force[static_cast<std::size_t>(t[1])][a] -= ga[a];
      force[static_cast<std::size_t>(t[2])][a] -= gb[a];
      force[static_cast<std::size_t>(t[0])][a] += ga[a] + gb[a];
    }
  }
  // The load that holds the patch is minus the membrane force: on the right edge (nodes 1, 2)
  // along x, on the top edge (nodes 2, 3) along y.
  const double load_x = -(force[1][0] + force[2][0]);
  const double load_y = -(force[2][1] + force[3][1]);
  return {load_x / l2, load_y / l1};
}

/// lambda2 with tau2 = 0 by bisection (tau2 grows with lambda2).
template <class Law> double free_lambda2(const Law& law, double l1) {
  double low = 0.05;
  double high = 2.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (low + high);
    (patch_tensions(law, l1, mid)[1] > 0.0 ? high : low) = mid;
  }
  return 0.5 * (low + high);
}

TEST(MembraneElasticity, NeoHookeanUniaxialStretchIsExact) {
  const double g = 2.5;
  const NeoHookeanLaw law{g};
  for (double l1 : {1.0, 1.05, 1.2, 1.5, 2.0, 3.0}) {
    const double l2 = free_lambda2(law, l1);
    // Exact: lambda2 = lambda1^-1/2, tau1 = G_s (lambda1^3 - 1) / lambda1^(3/2). The tolerance
    // 1e-8 is the round-off of the bisection and of a tension that vanishes at lambda1 = 1.
    EXPECT_NEAR(l2, 1.0 / std::sqrt(l1), 1e-8) << l1;
    EXPECT_NEAR(patch_tensions(law, l1, l2)[0], g * (l1 * l1 * l1 - 1.0) / std::pow(l1, 1.5),
                1e-8 * g)
        << l1;
  }
}

TEST(MembraneElasticity, SkalakUniaxialStretchIsExact) {
  for (double c : {0.5, 1.0, 10.0}) {
    const double g = 0.7;
    const SkalakLaw law{g, c};
    for (double l1 : {1.0, 1.1, 1.4, 2.0}) {
      const double l2 = free_lambda2(law, l1);
      // Exact: lambda2^2 = (1 + C lambda1^2) / (1 + C lambda1^4),
      // tau1 = (G_s lambda1 / lambda2)(lambda1^2 - 1)[1 + C lambda2^2 / (1 + C lambda1^4)].
      const double l2_exact = std::sqrt((1.0 + c * l1 * l1) / (1.0 + c * l1 * l1 * l1 * l1));
      const double tau_exact = g * l1 / l2_exact * (l1 * l1 - 1.0) *
                               (1.0 + c * l2_exact * l2_exact / (1.0 + c * l1 * l1 * l1 * l1));
      EXPECT_NEAR(l2, l2_exact, 1e-8) << "C " << c << " lambda1 " << l1;
      EXPECT_NEAR(patch_tensions(law, l1, l2)[0], tau_exact, 1e-8 * g * (1.0 + c))
          << "C " << c << " lambda1 " << l1;
    }
  }
}

TEST(MembraneElasticity, SmallStrainModuliAreTheParameters) {
  // Pure shear lambda1 = 1 + e, lambda2 = 1/(1 + e): tau1 - tau2 = 4 G_s e + O(e^2); isotropic
  // dilation lambda1 = lambda2 = 1 + e: tau = 2 K_s e + O(e^2) with K_s = G_s (1 + 2C) (Skalak)
  // or 3 G_s (neo-Hookean). e = 1e-6: the O(e^2) terms are 1e-6 relative.
  const double e = 1e-6;
  const double g = 1.3;
  const double c = 2.0;
  const SkalakLaw skalak{g, c};
  const NeoHookeanLaw neo{g};
  const auto shear = patch_tensions(skalak, 1.0 + e, 1.0 / (1.0 + e));
  EXPECT_NEAR((shear[0] - shear[1]) / (4.0 * e), g, 1e-5 * g);
  const auto neo_shear = patch_tensions(neo, 1.0 + e, 1.0 / (1.0 + e));
  EXPECT_NEAR((neo_shear[0] - neo_shear[1]) / (4.0 * e), g, 1e-5 * g);
  EXPECT_NEAR(patch_tensions(skalak, 1.0 + e, 1.0 + e)[0] / (2.0 * e), g * (1.0 + 2.0 * c),
              1e-5 * g * (1.0 + 2.0 * c));
  EXPECT_NEAR(patch_tensions(neo, 1.0 + e, 1.0 + e)[0] / (2.0 * e), 3.0 * g, 1e-5 * 3.0 * g);
}

} // namespace
