#include "geometry/shapes.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

namespace cortexflow::geometry {

namespace {

Vector3 normalised_direction(std::string_view owner, std::string_view name, const Vector3& v) {
  for (int i = 0; i < 3; ++i) {
    require_finite(owner, std::string(name) + "[" + std::to_string(i) + "]", v[i]);
  }
  const double length = v.norm();
  if (!(length > 0.0)) {
    std::ostringstream value;
    value << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
    throw_parameter_error(owner, name, value.str(), "a non-zero vector");
  }
  return v / length;
}

std::string format_vector(const Vector3& v) {
  std::ostringstream out;
  out.precision(12);
  out << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return out.str();
}

} // namespace

Wall::Wall(const Vector3& normal, double dist)
    : normal_(normalised_direction("Wall", "normal", normal)), dist_(dist) {
  require_finite("Wall", "dist", dist_);
}

double Wall::signed_distance(const Vector3& point) const {
  return normal_.dot(point) - dist_;
}

void Wall::check_fits(const Box& box) const {
  // The plane must cut the box, else the wall is either all solid or absent.
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (int corner = 0; corner < 8; ++corner) {
    Vector3 p;
    for (int axis = 0; axis < 3; ++axis) {
      p[axis] = ((corner >> axis) & 1) != 0 ? box.lengths()[axis] : 0.0;
    }
    lowest = std::min(lowest, normal_.dot(p));
    highest = std::max(highest, normal_.dot(p));
  }
  if (!(dist_ >= lowest && dist_ < highest)) {
    std::ostringstream allowed;
    allowed.precision(12);
    allowed << "a plane that cuts the box: " << lowest << " <= dist < " << highest << " for normal "
            << format_vector(normal_);
    throw_parameter_error("Wall", "dist", dist_, allowed.str());
  }
}

std::string Wall::describe() const {
  std::ostringstream out;
  out.precision(12);
  out << "Wall(normal=" << format_vector(normal_) << ", dist=" << dist_ << ")";
  return out.str();
}

Pipe::Pipe(const Vector3& center, const Vector3& axis, double radius)
    : center_(center), axis_(normalised_direction("Pipe", "axis", axis)), radius_(radius) {
  for (int i = 0; i < 3; ++i) {
    require_finite("Pipe", "center[" + std::to_string(i) + "]", center_[i]);
  }
  require_positive("Pipe", "radius", radius_);
}

double Pipe::signed_distance(const Vector3& point) const {
  const Vector3 relative = point - center_;
  const Vector3 radial = relative - relative.dot(axis_) * axis_;
  return radius_ - radial.norm();
}

void Pipe::check_fits(const Box& box) const {
  for (int axis = 0; axis < 3; ++axis) {
    if (!(center_[axis] >= 0.0 && center_[axis] <= box.lengths()[axis])) {
      std::ostringstream allowed;
      allowed.precision(12);
      allowed << "a point inside the box, 0 <= center[" << axis << "] <= " << box.lengths()[axis];
      throw_parameter_error("Pipe", "center[" + std::to_string(axis) + "]", center_[axis],
                            allowed.str());
    }
  }
}

std::string Pipe::describe() const {
  std::ostringstream out;
  out.precision(12);
  out << "Pipe(center=" << format_vector(center_) << ", axis=" << format_vector(axis_)
      << ", radius=" << radius_ << ")";
  return out.str();
}

} // namespace cortexflow::geometry
