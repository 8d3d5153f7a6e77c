// Bindings of core/geometry: shapes for boundaries (cortexflow.shapes).

#include "bindings.hpp"

#include "geometry/shapes.hpp"
#include "utils/errors.hpp"

#include <pybind11/stl.h>

#include <limits>

namespace py = pybind11;

namespace cortexflow::bindings {

namespace {

using Triple = std::array<double, 3>;

geometry::Vector3 to_vector(const Triple& a) {
  return {a[0], a[1], a[2]};
}
Triple to_triple(const geometry::Vector3& v) {
  return {v[0], v[1], v[2]};
}

} // namespace

void bind_geometry(py::module_& module) {
  auto shapes = module.def_submodule("shapes", "Shapes that mark solid regions");
  py::class_<geometry::Shape, std::shared_ptr<geometry::Shape>>(shapes, "Shape")
      .def(
          "signed_distance",
          [](const geometry::Shape& shape, const Triple& point) {
            return shape.signed_distance(to_vector(point));
          },
          py::arg("point"), "Signed distance of a point: < 0 in the solid, > 0 in the fluid.")
      .def(
          "signed_distances",
          [](const geometry::Shape& shape,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& points) {
            if (points.ndim() != 2 || points.shape(1) != 3) {
              throw ParameterError("Shape.signed_distances: points: an (n, 3) array is needed");
            }
            const auto n = static_cast<std::size_t>(points.shape(0));
            py::array_t<double> out(static_cast<py::ssize_t>(n));
            const double* p = points.data();
            double* d = out.mutable_data();
            for (std::size_t i = 0; i < n; ++i) {
              d[i] = shape.signed_distance(geometry::Vector3(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
            }
            return out;
          },
          py::arg("points"), "Signed distances of (n, 3) points, one loop in C++.")
      .def("__repr__", &describe_if_constructed<geometry::Shape>);
  py::class_<geometry::Wall, geometry::Shape, std::shared_ptr<geometry::Wall>>(
      shapes, "Wall",
      "Plane normal . x = dist; solid behind the plane, fluid on the side the normal points to.")
      .def(py::init([](const Triple& normal, double dist) {
             return std::make_shared<geometry::Wall>(to_vector(normal), dist);
           }),
           py::kw_only(), py::arg("normal"), py::arg("dist"))
      .def_property_readonly("normal",
                             [](const geometry::Wall& w) { return to_triple(w.normal()); })
      .def_property_readonly("dist", &geometry::Wall::dist);
  py::class_<geometry::Pipe, geometry::Shape, std::shared_ptr<geometry::Pipe>>(
      shapes, "Pipe", "Circular pipe around center + s * axis; fluid inside radius.")
      .def(py::init([](const Triple& center, const Triple& axis, double radius) {
             return std::make_shared<geometry::Pipe>(to_vector(center), to_vector(axis), radius);
           }),
           py::kw_only(), py::arg("center"), py::arg("axis"), py::arg("radius"))
      .def_property_readonly("center",
                             [](const geometry::Pipe& p) { return to_triple(p.center()); })
      .def_property_readonly("axis", [](const geometry::Pipe& p) { return to_triple(p.axis()); })
      .def_property_readonly("radius", &geometry::Pipe::radius);
  py::class_<geometry::Cuboid, geometry::Shape, std::shared_ptr<geometry::Cuboid>>(
      shapes, "Box", "Solid axis-aligned box between the corners lower and upper.")
      .def(py::init([](const Triple& lower, const Triple& upper) {
             return std::make_shared<geometry::Cuboid>(to_vector(lower), to_vector(upper));
           }),
           py::kw_only(), py::arg("lower"), py::arg("upper"));
  py::class_<geometry::Sphere, geometry::Shape, std::shared_ptr<geometry::Sphere>>(
      shapes, "Sphere", "Solid sphere (an obstacle).")
      .def(py::init([](const Triple& center, double radius) {
             return std::make_shared<geometry::Sphere>(to_vector(center), radius);
           }),
           py::kw_only(), py::arg("center"), py::arg("radius"));
  py::class_<geometry::Cylinder, geometry::Shape, std::shared_ptr<geometry::Cylinder>>(
      shapes, "Cylinder",
      "Solid cylinder (an obstacle) around center + s * axis, |s| <= length / 2.")
      .def(py::init([](const Triple& center, const Triple& axis, double radius, double length) {
             return std::make_shared<geometry::Cylinder>(to_vector(center), to_vector(axis), radius,
                                                         length);
           }),
           py::kw_only(), py::arg("center"), py::arg("axis"), py::arg("radius"),
           py::arg("length") = std::numeric_limits<double>::infinity());
  py::class_<geometry::Union, geometry::Shape, std::shared_ptr<geometry::Union>>(
      shapes, "Union", "Solid wherever any of the shapes is solid.")
      .def(py::init<std::vector<std::shared_ptr<const geometry::Shape>>>(), py::arg("shapes"));
  py::class_<geometry::Difference, geometry::Shape, std::shared_ptr<geometry::Difference>>(
      shapes, "Difference", "Solid where a is solid and b is not.")
      .def(py::init<std::shared_ptr<const geometry::Shape>,
                    std::shared_ptr<const geometry::Shape>>(),
           py::arg("a"), py::arg("b"));
  py::class_<geometry::Inverse, geometry::Shape, std::shared_ptr<geometry::Inverse>>(
      shapes, "Inverse", "Solid where the shape is fluid and the other way round.")
      .def(py::init<std::shared_ptr<const geometry::Shape>>(), py::arg("shape"));
  py::class_<geometry::Bifurcation, geometry::Shape, std::shared_ptr<geometry::Bifurcation>>(
      shapes, "Bifurcation",
      "Vessel bifurcation, fluid inside: parent pipe along axis up to center, two daughters at "
      "+-angle/2 in the plane of axis and spread; reversed flow makes it a confluence.")
      .def(py::init([](const Triple& center, const Triple& axis, const Triple& spread,
                       double parent_radius, double daughter_radius, double angle,
                       double parent_length, double daughter_length) {
             return std::make_shared<geometry::Bifurcation>(geometry::Bifurcation::Parameters{
                 to_vector(center), to_vector(axis), to_vector(spread), parent_radius,
                 daughter_radius, angle, parent_length, daughter_length});
           }),
           py::kw_only(), py::arg("center"), py::arg("axis"), py::arg("spread"),
           py::arg("parent_radius"), py::arg("daughter_radius"), py::arg("angle"),
           py::arg("parent_length"), py::arg("daughter_length"))
      .def_property_readonly("ends", [](const geometry::Bifurcation& b) {
        const auto e = b.ends();
        return std::array<Triple, 3>{to_triple(e[0]), to_triple(e[1]), to_triple(e[2])};
      });
}

} // namespace cortexflow::bindings
