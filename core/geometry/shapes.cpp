#include "geometry/shapes.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>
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

namespace cortexflow::geometry {

namespace {

void require_inside_box(std::string_view owner, std::string_view what, const Vector3& point,
                        const Box& box) {
  for (int axis = 0; axis < 3; ++axis) {
    const double length = box.lengths()[axis];
    const double tolerance = 1e-9 * length;
    if (point[axis] < -tolerance || point[axis] > length + tolerance) {
      std::ostringstream allowed;
      allowed.precision(12);
      allowed << "a point inside the box [0, " << box.lengths()[0] << "] x [0, " << box.lengths()[1]
              << "] x [0, " << box.lengths()[2] << "]";
      throw_parameter_error(owner, what, format_vector(point), allowed.str());
    }
  }
}

/// Signed distance to a solid finite cylinder (flat ends); infinite length gives the radial part.
double cylinder_distance(const Vector3& point, const Vector3& center, const Vector3& axis,
                         double radius, double length) {
  const Vector3 relative = point - center;
  const double along = relative.dot(axis);
  const double radial = (relative - along * axis).norm() - radius;
  if (!std::isfinite(length)) {
    return radial;
  }
  const double axial = std::abs(along) - 0.5 * length;
  const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return outside + std::min(std::max(radial, axial), 0.0);
}

} // namespace

Cuboid::Cuboid(const Vector3& lower, const Vector3& upper) : lower_(lower), upper_(upper) {
  for (int axis = 0; axis < 3; ++axis) {
    require_finite("Box", "lower[" + std::to_string(axis) + "]", lower_[axis]);
    require_finite("Box", "upper[" + std::to_string(axis) + "]", upper_[axis]);
    if (!(upper_[axis] > lower_[axis])) {
      throw_parameter_error("Box", "upper[" + std::to_string(axis) + "]", upper_[axis],
                            "a number > lower[" + std::to_string(axis) +
                                "] = " + format_value(lower_[axis]));
    }
  }
}

double Cuboid::signed_distance(const Vector3& point) const {
  const Vector3 center = 0.5 * (lower_ + upper_);
  const Vector3 half = 0.5 * (upper_ - lower_);
  const Vector3 q = (point - center).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

void Cuboid::check_fits(const Box& box) const {
  for (int axis = 0; axis < 3; ++axis) {
    if (upper_[axis] <= 0.0 || lower_[axis] >= box.lengths()[axis]) {
      throw_parameter_error("Box", "corners", describe(), "a box that overlaps the simulation box");
    }
  }
}

std::string Cuboid::describe() const {
  return "Box(lower=" + format_vector(lower_) + ", upper=" + format_vector(upper_) + ")";
}

Sphere::Sphere(const Vector3& center, double radius) : center_(center), radius_(radius) {
  for (int i = 0; i < 3; ++i) {
    require_finite("Sphere", "center[" + std::to_string(i) + "]", center_[i]);
  }
  require_positive("Sphere", "radius", radius_);
}

double Sphere::signed_distance(const Vector3& point) const {
  return (point - center_).norm() - radius_;
}

void Sphere::check_fits(const Box& box) const {
  for (int axis = 0; axis < 3; ++axis) {
    if (center_[axis] + radius_ <= 0.0 || center_[axis] - radius_ >= box.lengths()[axis]) {
      throw_parameter_error("Sphere", "center", format_vector(center_),
                            "a sphere that overlaps the simulation box");
    }
  }
}

std::string Sphere::describe() const {
  return "Sphere(center=" + format_vector(center_) + ", radius=" + format_value(radius_) + ")";
}

Cylinder::Cylinder(const Vector3& center, const Vector3& axis, double radius, double length)
    : center_(center), axis_(normalised_direction("Cylinder", "axis", axis)), radius_(radius),
      length_(length) {
  for (int i = 0; i < 3; ++i) {
    require_finite("Cylinder", "center[" + std::to_string(i) + "]", center_[i]);
  }
  require_positive("Cylinder", "radius", radius_);
  if (std::isnan(length_) || !(length_ > 0.0)) {
    throw_parameter_error("Cylinder", "length", length_, "a number > 0 (inf for no ends)");
  }
}

double Cylinder::signed_distance(const Vector3& point) const {
  return cylinder_distance(point, center_, axis_, radius_, length_);
}

void Cylinder::check_fits(const Box& box) const {
  require_inside_box("Cylinder", "center", center_, box);
}

std::string Cylinder::describe() const {
  return "Cylinder(center=" + format_vector(center_) + ", axis=" + format_vector(axis_) +
         ", radius=" + format_value(radius_) + ", length=" + format_value(length_) + ")";
}

Union::Union(std::vector<std::shared_ptr<const Shape>> shapes) : shapes_(std::move(shapes)) {
  if (shapes_.empty()) {
    throw_parameter_error("Union", "shapes", "[]", "a list of at least one shape");
  }
  for (const auto& shape : shapes_) {
    if (!shape) {
      throw_parameter_error("Union", "shapes", "a list with None", "shapes only");
    }
  }
}

double Union::signed_distance(const Vector3& point) const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& shape : shapes_) {
    d = std::min(d, shape->signed_distance(point));
  }
  return d;
}

void Union::check_fits(const Box& box) const {
  for (const auto& shape : shapes_) {
    shape->check_fits(box);
  }
}

std::string Union::describe() const {
  std::string out = "Union([";
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    out += (k > 0 ? ", " : "") + shapes_[k]->describe();
  }
  return out + "])";
}

Difference::Difference(std::shared_ptr<const Shape> solid, std::shared_ptr<const Shape> removed)
    : solid_(std::move(solid)), removed_(std::move(removed)) {
  if (!solid_ || !removed_) {
    throw_parameter_error("Difference", solid_ ? "b" : "a", "None", "a shape (cf.shapes)");
  }
}

double Difference::signed_distance(const Vector3& point) const {
  return std::max(solid_->signed_distance(point), -removed_->signed_distance(point));
}

void Difference::check_fits(const Box& box) const {
  solid_->check_fits(box);
}

std::string Difference::describe() const {
  return "Difference(" + solid_->describe() + ", " + removed_->describe() + ")";
}

Inverse::Inverse(std::shared_ptr<const Shape> shape) : shape_(std::move(shape)) {
  if (!shape_) {
    throw_parameter_error("Inverse", "shape", "None", "a shape");
  }
}

double Inverse::signed_distance(const Vector3& point) const {
  return -shape_->signed_distance(point);
}

void Inverse::check_fits(const Box& box) const {
  shape_->check_fits(box);
}

std::string Inverse::describe() const {
  return "Inverse(" + shape_->describe() + ")";
}

Bifurcation::Bifurcation(const Parameters& parameters) : p_(parameters) {
  constexpr std::string_view owner = "Bifurcation";
  for (int i = 0; i < 3; ++i) {
    require_finite(owner, "center[" + std::to_string(i) + "]", p_.center[i]);
  }
  p_.axis = normalised_direction(owner, "axis", p_.axis);
  // The spread direction is made perpendicular to the axis.
  const Vector3 spread = p_.spread - p_.spread.dot(p_.axis) * p_.axis;
  if (!(spread.norm() > 1e-12 * p_.spread.norm())) {
    throw_parameter_error(owner, "spread", format_vector(p_.spread),
                          "a direction not parallel to axis");
  }
  p_.spread = normalised_direction(owner, "spread", spread);
  require_positive(owner, "parent_radius", p_.parent_radius);
  require_positive(owner, "daughter_radius", p_.daughter_radius);
  require_positive(owner, "parent_length", p_.parent_length);
  require_positive(owner, "daughter_length", p_.daughter_length);
  require_finite(owner, "angle", p_.angle);
  if (!(p_.angle > 0.0 && p_.angle < M_PI)) {
    throw_parameter_error(owner, "angle", p_.angle, "0 < angle < pi (radians)");
  }
  const double c = std::cos(0.5 * p_.angle);
  const double s = std::sin(0.5 * p_.angle);
  daughter_directions_ = {c * p_.axis + s * p_.spread, c * p_.axis - s * p_.spread};
}

double Bifurcation::signed_distance(const Vector3& point) const {
  // Fluid is the union of the parent, the daughters and the junction sphere: the distance into
  // the fluid is the largest of the parts' inside distances.
  double inside = p_.parent_radius - (point - p_.center).norm();
  inside = std::max(inside, -cylinder_distance(point, p_.center - 0.5 * p_.parent_length * p_.axis,
                                               p_.axis, p_.parent_radius, p_.parent_length));
  for (const auto& direction : daughter_directions_) {
    inside =
        std::max(inside, -cylinder_distance(point, p_.center + 0.5 * p_.daughter_length * direction,
                                            direction, p_.daughter_radius, p_.daughter_length));
  }
  return inside;
}

std::array<Vector3, 3> Bifurcation::ends() const {
  return {p_.center - p_.parent_length * p_.axis,
          p_.center + p_.daughter_length * daughter_directions_[0],
          p_.center + p_.daughter_length * daughter_directions_[1]};
}

void Bifurcation::check_fits(const Box& box) const {
  const auto e = ends();
  require_inside_box("Bifurcation", "center", p_.center, box);
  require_inside_box("Bifurcation", "parent end (center - parent_length * axis)", e[0], box);
  require_inside_box("Bifurcation", "first daughter end", e[1], box);
  require_inside_box("Bifurcation", "second daughter end", e[2], box);
}

std::string Bifurcation::describe() const {
  std::ostringstream out;
  out.precision(12);
  out << "Bifurcation(center=" << format_vector(p_.center) << ", axis=" << format_vector(p_.axis)
      << ", spread=" << format_vector(p_.spread) << ", parent_radius=" << p_.parent_radius
      << ", daughter_radius=" << p_.daughter_radius << ", angle=" << p_.angle
      << ", parent_length=" << p_.parent_length << ", daughter_length=" << p_.daughter_length
      << ")";
  return out.str();
}

} // namespace cortexflow::geometry
