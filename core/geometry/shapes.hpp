#pragma once
// Shapes that mark solid regions for boundaries. A shape is a signed distance function:
// negative inside the solid, positive in the fluid. Shapes are evaluated once, when the
// boundary mask is built (never per time step), so a virtual call per point is fine here.

#include "geometry/box.hpp"

#include <memory>
#include <string>
#include <vector>

namespace cortexflow::geometry {

class Shape {
public:
  virtual ~Shape() = default;
  /// Signed distance of `point` to the surface: < 0 in the solid, > 0 in the fluid.
  [[nodiscard]] virtual double signed_distance(const Vector3& point) const = 0;
  /// Throws ParameterError when the shape cannot bound fluid in `box` (e.g. a wall outside it).
  virtual void check_fits(const Box& box) const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// Plane n.x = dist; the solid is the half space behind the plane (n.x < dist), the fluid is on
/// the side the normal points to (as ESPResSo's Wall). The normal is normalised on construction.
class Wall final : public Shape {
public:
  Wall(const Vector3& normal, double dist);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const Vector3& normal() const { return normal_; }
  [[nodiscard]] double dist() const { return dist_; }

private:
  Vector3 normal_;
  double dist_;
};

/// Circular pipe around the line center + s * axis; the fluid is inside (distance to the axis
/// below `radius`), the solid outside.
class Pipe final : public Shape {
public:
  Pipe(const Vector3& center, const Vector3& axis, double radius);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const Vector3& center() const { return center_; }
  [[nodiscard]] const Vector3& axis() const { return axis_; }
  [[nodiscard]] double radius() const { return radius_; }

private:
  Vector3 center_;
  Vector3 axis_;
  double radius_;
};

/// Axis-aligned solid box between `lower` and `upper` corners.
class Cuboid final : public Shape {
public:
  Cuboid(const Vector3& lower, const Vector3& upper);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  Vector3 lower_;
  Vector3 upper_;
};

/// Solid sphere.
class Sphere final : public Shape {
public:
  Sphere(const Vector3& center, double radius);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  Vector3 center_;
  double radius_;
};

/// Solid circular cylinder around center + s * axis, |s| <= length / 2 (infinite when length is
/// infinite): an obstacle. Pipe is the fluid-inside counterpart.
class Cylinder final : public Shape {
public:
  Cylinder(const Vector3& center, const Vector3& axis, double radius, double length);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  Vector3 center_;
  Vector3 axis_;
  double radius_;
  double length_;
};

/// Solid wherever any member is solid (signed distance: the minimum).
class Union final : public Shape {
public:
  explicit Union(std::vector<std::shared_ptr<const Shape>> shapes);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  std::vector<std::shared_ptr<const Shape>> shapes_;
};

/// Solid where `solid` is solid and `removed` is not.
class Difference final : public Shape {
public:
  Difference(std::shared_ptr<const Shape> solid, std::shared_ptr<const Shape> removed);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  std::shared_ptr<const Shape> solid_;
  std::shared_ptr<const Shape> removed_;
};

/// Solid where `shape` is fluid and the other way round.
class Inverse final : public Shape {
public:
  explicit Inverse(std::shared_ptr<const Shape> shape);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;

private:
  std::shared_ptr<const Shape> shape_;
};

/// A vessel bifurcation, fluid inside: a parent pipe of radius `parent_radius` that runs along
/// `axis` for `parent_length` up to the junction point `center`, and two daughter pipes of
/// radius `daughter_radius` and length `daughter_length` that leave the junction at +-angle/2
/// from the axis, in the plane spanned by `axis` and `spread`. A sphere of the parent radius
/// fills the junction. With the flow reversed it is a confluence. Solid everywhere else.
class Bifurcation final : public Shape {
public:
  struct Parameters {
    Vector3 center;
    Vector3 axis;
    Vector3 spread;
    double parent_radius;
    double daughter_radius;
    double angle;
    double parent_length;
    double daughter_length;
  };
  explicit Bifurcation(const Parameters& parameters);
  [[nodiscard]] double signed_distance(const Vector3& point) const override;
  void check_fits(const Box& box) const override;
  [[nodiscard]] std::string describe() const override;
  /// The open ends: parent inlet and the two daughter outlets.
  [[nodiscard]] std::array<Vector3, 3> ends() const;

private:
  Parameters p_;
  std::array<Vector3, 2> daughter_directions_{};
};

} // namespace cortexflow::geometry
