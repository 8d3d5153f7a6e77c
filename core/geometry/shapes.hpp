#pragma once
// Shapes that mark solid regions for boundaries. A shape is a signed distance function:
// negative inside the solid, positive in the fluid. Shapes are evaluated once, when the
// boundary mask is built (never per time step), so a virtual call per point is fine here.

#include "geometry/box.hpp"

#include <memory>
#include <string>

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

} // namespace cortexflow::geometry
