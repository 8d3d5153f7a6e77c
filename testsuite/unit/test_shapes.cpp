// Shapes: signed distances, normalisation and the checks against the box.

#include "geometry/shapes.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using namespace cortexflow;
using geometry::Vector3;

TEST(Shapes, WallSignedDistanceWithNormalisedNormal) {
  const geometry::Wall wall(Vector3(0, 2, 0), 1.5);
  EXPECT_DOUBLE_EQ(wall.normal().norm(), 1.0);
  EXPECT_DOUBLE_EQ(wall.signed_distance(Vector3(3, 4, 5)), 2.5);
  EXPECT_LT(wall.signed_distance(Vector3(0, 1, 0)), 0.0);
}

TEST(Shapes, WallOutsideTheBoxIsRefused) {
  const geometry::Box box(Vector3(10, 10, 10), {true, true, true});
  EXPECT_NO_THROW(geometry::Wall(Vector3(0, 1, 0), 1.0).check_fits(box));
  EXPECT_THROW(geometry::Wall(Vector3(0, 1, 0), 11.0).check_fits(box), ParameterError);
  EXPECT_THROW(geometry::Wall(Vector3(0, 1, 0), -1.0).check_fits(box), ParameterError);
}

TEST(Shapes, ZeroNormalIsRefused) {
  EXPECT_THROW(geometry::Wall(Vector3(0, 0, 0), 1.0), ParameterError);
}

TEST(Shapes, PipeIsFluidInside) {
  const geometry::Pipe pipe(Vector3(5, 5, 0), Vector3(0, 0, 3), 2.0);
  EXPECT_DOUBLE_EQ(pipe.axis().norm(), 1.0);
  EXPECT_DOUBLE_EQ(pipe.signed_distance(Vector3(5, 5, 7)), 2.0);
  EXPECT_DOUBLE_EQ(pipe.signed_distance(Vector3(8, 5, 1)), -1.0);
  EXPECT_THROW(geometry::Pipe(Vector3(5, 5, 0), Vector3(0, 0, 1), -1.0), ParameterError);
}

TEST(Shapes, ErrorNamesTheParameterAndRange) {
  try {
    geometry::Wall(Vector3(0, 1, 0), std::nan(""));
    FAIL() << "expected ParameterError";
  } catch (const ParameterError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("dist"), std::string::npos);
    EXPECT_NE(message.find("finite"), std::string::npos);
  }
}

} // namespace

namespace {

using cortexflow::geometry::Vector3;
namespace geometry = cortexflow::geometry;

TEST(Shapes, CuboidSphereCylinderDistances) {
  const geometry::Cuboid box(Vector3(0, 0, 0), Vector3(2, 4, 6));
  EXPECT_DOUBLE_EQ(box.signed_distance(Vector3(1, 2, 3)), -1.0); // nearest face x = 0 or 2
  EXPECT_DOUBLE_EQ(box.signed_distance(Vector3(5, 2, 3)), 3.0);
  EXPECT_DOUBLE_EQ(box.signed_distance(Vector3(5, 8, 3)), 5.0); // corner region: hypot(3, 4)
  const geometry::Sphere sphere(Vector3(1, 1, 1), 2.0);
  EXPECT_DOUBLE_EQ(sphere.signed_distance(Vector3(1, 1, 4)), 1.0);
  const geometry::Cylinder finite(Vector3(0, 0, 0), Vector3(0, 0, 2), 1.0, 4.0);
  EXPECT_DOUBLE_EQ(finite.signed_distance(Vector3(0, 0, 0)), -1.0);
  EXPECT_DOUBLE_EQ(finite.signed_distance(Vector3(0, 0, 5)), 3.0);
  EXPECT_DOUBLE_EQ(finite.signed_distance(Vector3(4, 0, 6)), 5.0); // hypot(3, 4) to the rim
  const geometry::Cylinder infinite(Vector3(0, 0, 0), Vector3(0, 0, 1), 1.0,
                                    std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(infinite.signed_distance(Vector3(3, 0, 100)), 2.0);
}

TEST(Shapes, UnionDifferenceInverse) {
  auto a = std::make_shared<geometry::Sphere>(Vector3(0, 0, 0), 2.0);
  auto b = std::make_shared<geometry::Sphere>(Vector3(3, 0, 0), 2.0);
  const geometry::Union both({a, b});
  EXPECT_LT(both.signed_distance(Vector3(4, 0, 0)), 0.0);
  EXPECT_LT(both.signed_distance(Vector3(-1, 0, 0)), 0.0);
  const geometry::Difference cut(a, b);
  EXPECT_GT(cut.signed_distance(Vector3(1.5, 0, 0)), 0.0); // inside both: removed
  EXPECT_LT(cut.signed_distance(Vector3(-1.5, 0, 0)), 0.0);
  const geometry::Inverse inside_out(a);
  EXPECT_DOUBLE_EQ(inside_out.signed_distance(Vector3(0, 0, 0)), 2.0 * -(-1.0));
  EXPECT_THROW(geometry::Union({}), cortexflow::ParameterError);
}

TEST(Shapes, BifurcationIsFluidInItsThreeBranches) {
  geometry::Bifurcation::Parameters p{
      Vector3(20, 20, 5), Vector3(1, 0, 0), Vector3(0, 1, 0), 4.0, 3.0, M_PI / 2, 20.0, 15.0};
  const geometry::Bifurcation vessel(p);
  EXPECT_GT(vessel.signed_distance(Vector3(10, 20, 5)), 3.9); // parent axis
  const double c = std::cos(M_PI / 4);
  EXPECT_GT(vessel.signed_distance(Vector3(20 + 10 * c, 20 + 10 * c, 5)), 2.9); // daughter axis
  EXPECT_GT(vessel.signed_distance(Vector3(20 + 10 * c, 20 - 10 * c, 5)), 2.9);
  EXPECT_LT(vessel.signed_distance(Vector3(30, 20, 5)), 0.0); // between the daughters: solid
  EXPECT_LT(vessel.signed_distance(Vector3(10, 30, 5)), 0.0);
  const auto ends = vessel.ends();
  EXPECT_NEAR(ends[0][0], 0.0, 1e-12);
  EXPECT_NEAR(ends[1][1], 20 + 15 * c, 1e-12);
  EXPECT_NO_THROW(vessel.check_fits(geometry::Box(Vector3(40, 40, 10), {false, true, true})));
  EXPECT_THROW(vessel.check_fits(geometry::Box(Vector3(30, 40, 10), {false, true, true})),
               cortexflow::ParameterError);
  p.angle = M_PI;
  EXPECT_THROW(geometry::Bifurcation{p}, cortexflow::ParameterError);
}

} // namespace
