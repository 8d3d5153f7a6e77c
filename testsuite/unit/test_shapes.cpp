// Shapes: signed distances, normalisation and the checks against the box.

#include "geometry/shapes.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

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
