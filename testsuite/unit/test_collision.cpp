// Collision invariants on a periodic box: mass and momentum are conserved to round-off without
// force; with a uniform body force F the total momentum grows by exactly F per node and step
// (Guo forcing with u = (j + F/2)/rho: Krueger et al. 2017, eq. 6.14-6.16).

#include "lb/d3q19.hpp"
#include "lb/lb_fluid.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using namespace cortexflow;

struct Scene {
  std::shared_ptr<lb::LBFluid> fluid;
  geometry::Box box{geometry::Vector3(6, 5, 4), {true, true, true}};
};

Scene make_scene(const std::string& collision, std::array<double, 3> force, unsigned seed) {
  lb::LBParameters p;
  p.collision = collision;
  p.kinematic_viscosity = 0.05;
  p.ext_force_density = force;
  Scene scene;
  scene.fluid = std::make_shared<lb::LBFluid>(p);
  scene.fluid->attach(scene.box, 1.0);
  // Random populations close to rest equilibrium, so the collision has work to do.
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> perturbation(-0.1, 0.1);
  auto& f = scene.fluid->populations();
  const auto count = scene.fluid->block().padded_count();
  for (int i = 0; i < lb::d3q19::q; ++i) {
    for (lb::Index node = 0; node < count; ++node) {
      f[static_cast<std::size_t>(i * count + node)] =
          lb::d3q19::w[static_cast<std::size_t>(i)] * (1.0 + perturbation(engine));
    }
  }
  return scene;
}

void step(lb::LBFluid& fluid) {
  fluid.collide_and_stream();
  fluid.apply_bounce_back();
}

class CollisionInvariants : public ::testing::TestWithParam<std::string> {};

TEST_P(CollisionInvariants, ConservesMassAndMomentumWithoutForce) {
  auto scene = make_scene(GetParam(), {0.0, 0.0, 0.0}, 7);
  const double mass = scene.fluid->total_mass();
  const auto momentum = scene.fluid->total_momentum();
  for (int n = 0; n < 10; ++n) {
    step(*scene.fluid);
  }
  // Relative 1e-14: 120 nodes x 19 populations summed in double, round-off ~1e-15.
  EXPECT_NEAR(scene.fluid->total_mass(), mass, 1e-14 * mass);
  const auto after = scene.fluid->total_momentum();
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(after[a], momentum[a], 1e-14 * mass);
  }
}

TEST_P(CollisionInvariants, BodyForceAddsExactMomentum) {
  const std::array<double, 3> force = {1e-4, -2e-4, 3e-5};
  auto scene = make_scene(GetParam(), force, 11);
  const auto before = scene.fluid->total_momentum();
  const int steps = 50;
  for (int n = 0; n < steps; ++n) {
    step(*scene.fluid);
  }
  const auto after = scene.fluid->total_momentum();
  const double volume = 6.0 * 5.0 * 4.0;
  for (std::size_t a = 0; a < 3; ++a) {
    const double expected = force[a] * volume * steps;
    // 1e-10 relative to the momentum gained: far above round-off (1e-14), far below any
    // systematic error of the forcing scheme (which would be O(1) in relative terms).
    EXPECT_NEAR(after[a] - before[a], expected, 1e-10 * std::abs(expected)) << a;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, CollisionInvariants, ::testing::Values("bgk", "trt"));

} // namespace
