// The packing sweep of cf.suspensions.fill: trilinear grid fields, and the pushes of two
// overlapping spheres and of a sphere at a wall against their closed forms.

#include "suspensions/packing_pushes.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using namespace cortexflow::suspensions;

/// A field f(x) tabulated on n^3 nodes from origin with spacing h.
template <class F> GridField tabulate(F f, int n, double origin, double h) {
  GridField g;
  g.counts = {n, n, n};
  g.origin = {origin, origin, origin};
  g.spacing = {h, h, h};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        g.values.push_back(f(origin + i * h, origin + j * h, origin + k * h));
      }
    }
  }
  return g;
}

/// A unit sphere: its signed distance |x| - 1, its gradient x / |x|, nodes on a latitude grid.
PackingShape unit_sphere() {
  PackingShape s;
  const auto norm = [](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); };
  s.distance =
      tabulate([&](double x, double y, double z) { return norm(x, y, z) - 1.0; }, 41, -2.0, 0.1);
  s.gradient[0] =
      tabulate([&](double x, double y, double z) { return x / std::max(norm(x, y, z), 1e-9); }, 41,
               -2.0, 0.1);
  s.gradient[1] =
      tabulate([&](double x, double y, double z) { return y / std::max(norm(x, y, z), 1e-9); }, 41,
               -2.0, 0.1);
  s.gradient[2] =
      tabulate([&](double x, double y, double z) { return z / std::max(norm(x, y, z), 1e-9); }, 41,
               -2.0, 0.1);
  for (int a = 0; a <= 12; ++a) {
    const double theta = std::numbers::pi * a / 12.0;
    for (int b = 0; b < (a == 0 || a == 12 ? 1 : 24); ++b) {
      const double phi = 2.0 * std::numbers::pi * b / 24.0;
      s.samples.insert(s.samples.end(), {std::sin(theta) * std::cos(phi),
                                         std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  s.radius = 1.0;
  return s;
}

/// Walls far away (a periodic box of 20 with the distance 10 everywhere).
PackingWalls open_box() {
  PackingWalls w;
  w.distance = tabulate([](double, double, double) { return 10.0; }, 2, 0.0, 20.0);
  for (auto& g : w.gradient) {
    g = tabulate([](double, double, double) { return 0.0; }, 2, 0.0, 20.0);
  }
  w.box = {20.0, 20.0, 20.0};
  return w;
}

const std::vector<double> identity2{1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1};

TEST(PackingPushes, TrilinearFieldsReproduceLinearFunctionsAndClampOutside) {
  const auto f = tabulate([](double x, double y, double z) { return 1.0 + 2.0 * x - y + 0.5 * z; },
                          5, 0.0, 0.5);
  // Trilinear interpolation is exact for a linear function (round-off only).
  EXPECT_NEAR(f.at(0.3, 1.1, 1.7), 1.0 + 0.6 - 1.1 + 0.85, 1e-12);
  // Outside the grid: the nearest edge value.
  EXPECT_NEAR(f.at(-3.0, 0.0, 0.0), 1.0, 1e-12);
  GridField bad = f;
  bad.values.pop_back();
  EXPECT_THROW(bad.validate("bad"), cortexflow::ParameterError);
}

TEST(PackingPushes, TwoOverlappingSpheresArePushedApartAlongTheirAxis) {
  const std::vector<PackingShape> shapes{unit_sphere()};
  const auto walls = open_box();
  // Centres 1.8 apart along x: the spheres overlap by 0.2, and the gap 0.1 asks 0.3 more.
  const std::vector<double> centres{9.1, 10.0, 10.0, 10.9, 10.0, 10.0};
  const auto pushes =
      packing_pushes(shapes, walls, {0, 0}, centres, identity2, {1.0, 1.0}, 0.1, {0, 1}, 2);
  // The deepest violation: the node at the tip, 0.8 from the other centre, 0.2 inside it, plus
  // the gap (the table's distance |x| - 1 is linear along the axis: exact up to its sampling).
  EXPECT_NEAR(pushes.deepest, 0.3, 1e-3);
  // Symmetric: equal and opposite along x, nothing across, no turn (by symmetry, round-off).
  EXPECT_LT(pushes.translation[0], 0.0);
  EXPECT_NEAR(pushes.translation[0], -pushes.translation[3], 1e-12);
  for (const int k : {1, 2, 4, 5}) {
    EXPECT_NEAR(pushes.translation[static_cast<std::size_t>(k)], 0.0, 1e-12);
  }
  for (const double r : pushes.rotation) {
    EXPECT_NEAR(r, 0.0, 1e-12);
  }
  // The depth-weighted average push of each cell is half the averaged depth, below half the
  // deepest.
  EXPECT_LT(-pushes.translation[0], 0.5 * pushes.deepest);
  EXPECT_GT(-pushes.translation[0], 0.1 * pushes.deepest);
  // Apart by more than their radii and the gap: nothing.
  const std::vector<double> apart{5.0, 10.0, 10.0, 7.2, 10.0, 10.0};
  const auto none =
      packing_pushes(shapes, walls, {0, 0}, apart, identity2, {1.0, 1.0}, 0.1, {0, 1}, 2);
  EXPECT_EQ(none.deepest, 0.0);
  EXPECT_EQ(none.translation[0], 0.0);
  // The scale shrinks the spheres: at scale 0.8 the same centres leave a gap of 0.2 > 0.1.
  const auto shrunk =
      packing_pushes(shapes, walls, {0, 0}, centres, identity2, {0.8, 0.8}, 0.1, {0, 1}, 2);
  EXPECT_EQ(shrunk.deepest, 0.0);
}

TEST(PackingPushes, ASphereAtAWallIsPushedAwayFromItAndBadIndicesAreRefused) {
  const std::vector<PackingShape> shapes{unit_sphere()};
  PackingWalls walls = open_box();
  // A wall at x = 0 (closed x axis): the exact distance near it is the box face's.
  walls.periodic = {false, true, true};
  walls.distance = tabulate([](double x, double, double) { return x; }, 21, 0.0, 1.0);
  walls.gradient[0] = tabulate([](double, double, double) { return 1.0; }, 21, 0.0, 1.0);
  walls.exact_below = 1.0;
  walls.box = {20.0, 20.0, 20.0};
  const std::vector<double> centre{1.05, 10.0, 10.0};
  const std::vector<double> identity(identity2.begin(), identity2.begin() + 9);
  const auto pushes = packing_pushes(shapes, walls, {0}, centre, identity, {1.0}, 0.2, {}, 1);
  // The node at x = 0.05 violates the gap 0.2 by 0.15.
  EXPECT_NEAR(pushes.deepest, 0.15, 1e-12);
  EXPECT_GT(pushes.translation[0], 0.0);
  EXPECT_NEAR(pushes.translation[1], 0.0, 1e-12);
  EXPECT_THROW((void)packing_pushes(shapes, walls, {1}, centre, identity, {1.0}, 0.2, {}, 1),
               cortexflow::ParameterError);
  EXPECT_THROW((void)packing_pushes(shapes, walls, {0}, centre, identity, {1.0}, 0.2, {0, 3}, 1),
               cortexflow::ParameterError);
}

} // namespace
