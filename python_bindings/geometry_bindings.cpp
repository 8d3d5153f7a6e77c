// Bindings of core/geometry: shapes for boundaries (cortexflow.shapes).

#include "bindings.hpp"

#include "geometry/shapes.hpp"

#include <pybind11/stl.h>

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
      .def("__repr__", &geometry::Shape::describe);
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
}

} // namespace cortexflow::bindings
