// Bindings of core/membrane: cf.Mesh.

#include "bindings.hpp"

#include "membrane/mesh.hpp"
#include "utils/errors.hpp"

#include <pybind11/stl.h>

#include <sstream>

namespace py = pybind11;

namespace cortexflow::bindings {

namespace {

using membrane::Mesh;
using membrane::Triangle;
using membrane::Vertex;

std::vector<Vertex> to_vertices(const py::array& array, const char* name) {
  if (array.ndim() != 2 || array.shape(1) != 3) {
    std::ostringstream shape;
    shape << "(";
    for (py::ssize_t d = 0; d < array.ndim(); ++d) {
      shape << (d > 0 ? ", " : "") << array.shape(d);
    }
    shape << ")";
    throw_parameter_error("Mesh", std::string(name) + " shape", shape.str(), "(N, 3)");
  }
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!values) {
    throw_parameter_error("Mesh", std::string(name) + " dtype", std::string(py::str(array.dtype())),
                          "numbers");
  }
  std::vector<Vertex> out(static_cast<std::size_t>(array.shape(0)));
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = {values.data()[3 * i], values.data()[3 * i + 1], values.data()[3 * i + 2]};
  }
  return out;
}

std::vector<Triangle> to_triangles(const py::array& array) {
  if (array.ndim() != 2 || array.shape(1) != 3) {
    throw_parameter_error("Mesh", "triangles shape", array.ndim() == 2 ? array.shape(1) : -1,
                          "an integer array of shape (M, 3)");
  }
  if (array.dtype().kind() != 'i' && array.dtype().kind() != 'u') {
    throw_parameter_error("Mesh", "triangles dtype", std::string(py::str(array.dtype())),
                          "integers (vertex indices)");
  }
  const auto values =
      py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(array);
  std::vector<Triangle> out(static_cast<std::size_t>(array.shape(0)));
  for (std::size_t t = 0; t < out.size(); ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      const long long v = values.data()[3 * t + k];
      if (v < 0 || v > std::numeric_limits<int>::max()) {
        // The value itself is named: an index the mesh's int storage cannot hold.
        throw_parameter_error("Mesh",
                              "triangles[" + std::to_string(t) + "][" + std::to_string(k) + "]", v,
                              "a vertex index 0 .. the vertex count - 1");
      }
      out[t][k] = static_cast<int>(v);
    }
  }
  return out;
}

template <std::size_t width, class T>
py::array_t<int> int_table(const std::vector<std::array<T, width>>& rows) {
  py::array_t<int> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(width)});
  auto* data = out.mutable_data();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t k = 0; k < width; ++k) {
      data[r * width + k] = static_cast<int>(rows[r][k]);
    }
  }
  return out;
}

py::array_t<int> int_array(const std::vector<int>& values) {
  py::array_t<int> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

/// The mesh's own vertices, or `positions` of the same vertex count.
std::vector<Vertex> positions_or_vertices(const Mesh& mesh,
                                          const std::optional<py::array>& positions) {
  if (!positions) {
    return mesh.vertices();
  }
  auto p = to_vertices(*positions, "positions");
  if (static_cast<int>(p.size()) != mesh.vertex_count()) {
    throw_parameter_error("Mesh", "positions count", p.size(),
                          "one position per vertex: " + std::to_string(mesh.vertex_count()));
  }
  return p;
}

} // namespace

void bind_membrane(py::module_& module) {
  py::class_<Mesh, std::shared_ptr<Mesh>>(
      module, "Mesh",
      "A closed, consistently oriented triangle mesh (outward normals), checked on construction.")
      .def(py::init([](const py::array& vertices, const py::array& triangles, bool reorient,
                       const std::array<double, 3>& period) {
             return std::make_shared<Mesh>(to_vertices(vertices, "vertices"),
                                           to_triangles(triangles), reorient, period);
           }),
           py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("reorient") = false,
           py::arg("period") = std::array<double, 3>{0.0, 0.0, 0.0},
           "vertices (N, 3), triangles (M, 3) vertex indices. reorient=True flips inconsistent "
           "or inward triangles instead of refusing them; period[a] > 0 closes the mesh through "
           "a periodic axis a of that length.")
      .def_property_readonly("vertex_count", &Mesh::vertex_count)
      .def_property_readonly("triangle_count", &Mesh::triangle_count)
      .def_property_readonly("edge_count", &Mesh::edge_count)
      .def_property_readonly("period", &Mesh::period)
      .def_property_readonly("was_reoriented", &Mesh::was_reoriented)
      .def_property_readonly(
          "vertices",
          [](const Mesh& mesh) {
            py::array_t<double> out(
                {static_cast<py::ssize_t>(mesh.vertex_count()), py::ssize_t{3}});
            std::copy_n(mesh.vertices().front().data(), 3 * mesh.vertices().size(),
                        out.mutable_data());
            return out;
          },
          "Vertex positions (N, 3).")
      .def_property_readonly(
          "triangles", [](const Mesh& mesh) { return int_table(mesh.triangles()); },
          "Triangles (M, 3), counter-clockwise seen from outside.")
      .def_property_readonly(
          "edges", [](const Mesh& mesh) { return int_table(mesh.edges()); },
          "Edges (E, 2) with a < b.")
      .def_property_readonly(
          "edge_triangles", [](const Mesh& mesh) { return int_table(mesh.edge_triangles()); },
          "Per edge (a, b): the triangle in which it runs a -> b and the one in which it runs "
          "b -> a.")
      .def_property_readonly(
          "dihedrals", [](const Mesh& mesh) { return int_table(mesh.dihedrals()); },
          "Per edge (a, b): the flap (c, a, b, d) of its triangles (a, b, c) and (b, a, d).")
      .def(
          "one_ring",
          [](const Mesh& mesh, int vertex) {
            if (vertex < 0 || vertex >= mesh.vertex_count()) {
              throw_parameter_error("Mesh", "vertex", vertex,
                                    "0 <= vertex < " + std::to_string(mesh.vertex_count()));
            }
            const auto& offsets = mesh.one_ring_offsets();
            const auto begin =
                mesh.one_ring_vertices().begin() + offsets[static_cast<std::size_t>(vertex)];
            const auto end =
                mesh.one_ring_vertices().begin() + offsets[static_cast<std::size_t>(vertex) + 1];
            return int_array(std::vector<int>(begin, end));
          },
          py::arg("vertex"), "Neighbours of `vertex`, counter-clockwise seen from outside.")
      .def_property_readonly("one_ring_offsets",
                             [](const Mesh& mesh) { return int_array(mesh.one_ring_offsets()); })
      .def_property_readonly("one_ring_vertices",
                             [](const Mesh& mesh) { return int_array(mesh.one_ring_vertices()); })
      .def_property_readonly("one_ring_triangles",
                             [](const Mesh& mesh) { return int_array(mesh.one_ring_triangles()); })
      .def(
          "volume",
          [](const Mesh& mesh, const std::optional<py::array>& positions) {
            return mesh.volume(positions_or_vertices(mesh, positions));
          },
          py::arg("positions") = py::none(),
          "Enclosed volume (per period for a periodic mesh) of the vertices or of `positions`.")
      .def(
          "area",
          [](const Mesh& mesh, const std::optional<py::array>& positions) {
            return mesh.area(positions_or_vertices(mesh, positions));
          },
          py::arg("positions") = py::none(), "Surface area.")
      .def(
          "centroid",
          [](const Mesh& mesh, const std::optional<py::array>& positions) {
            return mesh.centroid(positions_or_vertices(mesh, positions));
          },
          py::arg("positions") = py::none(),
          "Centroid of the enclosed volume (the vertex average for a periodic mesh).")
      .def("__repr__", [](const Mesh& mesh) {
        std::ostringstream out;
        out << "Mesh(" << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
            << " triangles)";
        return out.str();
      });
}

} // namespace cortexflow::bindings
