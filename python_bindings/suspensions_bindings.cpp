// Bindings of core/suspensions: the packing sweep of cf.suspensions.fill.

#include "bindings.hpp"

#include "suspensions/packing_pushes.hpp"
#include "utils/errors.hpp"

#include <pybind11/stl.h>

#include <string>

namespace py = pybind11;

namespace cortexflow::bindings {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The tables of one fill: the cell shapes and the walls, converted once.
struct Packing {
  std::vector<suspensions::PackingShape> shapes;
  suspensions::PackingWalls walls;
};

std::vector<double> flat(const Array& a) {
  return {a.data(), a.data() + a.size()};
}

/// A grid field from a 3-d array with its origin and spacing.
suspensions::GridField grid(const Array& values, const std::array<double, 3>& origin,
                            const std::array<double, 3>& spacing, const char* name) {
  if (values.ndim() != 3) {
    throw ParameterError(std::string("packing: ") + name + ": a 3-d array is needed");
  }
  suspensions::GridField field;
  for (int k = 0; k < 3; ++k) {
    field.counts[static_cast<std::size_t>(k)] = static_cast<int>(values.shape(k));
  }
  field.origin = origin;
  field.spacing = spacing;
  field.values = flat(values);
  field.validate(name);
  return field;
}

std::array<suspensions::GridField, 3> gradient(const Array& values,
                                               const std::array<double, 3>& origin,
                                               const std::array<double, 3>& spacing,
                                               const char* name) {
  if (values.ndim() != 4 || values.shape(0) != 3) {
    throw ParameterError(std::string("packing: ") + name + ": a (3, nx, ny, nz) array is needed");
  }
  std::array<suspensions::GridField, 3> out;
  const auto per = static_cast<std::size_t>(values.size() / 3);
  for (std::size_t k = 0; k < 3; ++k) {
    auto& field = out[k];
    for (int a = 0; a < 3; ++a) {
      field.counts[static_cast<std::size_t>(a)] = static_cast<int>(values.shape(a + 1));
    }
    field.origin = origin;
    field.spacing = spacing;
    field.values.assign(values.data() + k * per, values.data() + (k + 1) * per);
    field.validate(name);
  }
  return out;
}

/// The cell shapes: (samples (n, 3), distance (nx, ny, nz), gradient (3, nx, ny, nz), origin,
/// spacing, radius) each.
std::vector<suspensions::PackingShape> shapes_from(const py::list& shapes) {
  std::vector<suspensions::PackingShape> out;
  for (const auto& item : shapes) {
    const auto entry = item.cast<py::tuple>();
    if (entry.size() != 6) {
      throw ParameterError("packing: a shape is (samples, distance, gradient, origin, spacing, "
                           "radius)");
    }
    suspensions::PackingShape shape;
    const auto samples = entry[0].cast<Array>();
    if (samples.ndim() != 2 || samples.shape(1) != 3) {
      throw ParameterError("packing: samples: an (n, 3) array is needed");
    }
    shape.samples = flat(samples);
    const auto origin = entry[3].cast<std::array<double, 3>>();
    const auto h = entry[4].cast<double>();
    shape.distance = grid(entry[1].cast<Array>(), origin, {h, h, h}, "shape distance");
    shape.gradient = gradient(entry[2].cast<Array>(), origin, {h, h, h}, "shape gradient");
    shape.radius = entry[5].cast<double>();
    out.push_back(std::move(shape));
  }
  return out;
}

} // namespace

void bind_suspensions(py::module_& module) {
  auto m = module.def_submodule("suspensions", "The packing sweep of cf.suspensions.fill");
  py::class_<Packing>(m, "Packing")
      .def(
          py::init([](const py::list& shapes, const Array& wall_distance,
                      const Array& wall_gradient, const std::array<double, 3>& wall_spacing,
                      const std::array<double, 3>& box, const std::array<bool, 3>& periodic,
                      double exact_below, std::shared_ptr<const geometry::Shape> region,
                      const py::object& solid, double agrid) {
            Packing packing;
            packing.shapes = shapes_from(shapes);
            auto& walls = packing.walls;
            const std::array<double, 3> origin{0.5 * wall_spacing[0], 0.5 * wall_spacing[1],
                                               0.5 * wall_spacing[2]};
            walls.distance = grid(wall_distance, origin, wall_spacing, "wall distance");
            walls.gradient = gradient(wall_gradient, origin, wall_spacing, "wall gradient");
            walls.box = box;
            walls.periodic = periodic;
            walls.exact_below = exact_below;
            walls.region = std::move(region);
            walls.agrid = agrid;
            if (!solid.is_none()) {
              const auto nearest =
                  solid
                      .cast<py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>>();
              if (nearest.ndim() != 4 || nearest.shape(0) != 3 ||
                  nearest.size() != 3 * static_cast<py::ssize_t>(walls.distance.values.size())) {
                throw ParameterError("packing: nearest_solid: a (3, nx, ny, nz) index array on "
                                     "the wall grid is needed");
              }
              walls.nearest_solid.assign(nearest.data(), nearest.data() + nearest.size());
            }
            return packing;
          }),
          py::arg("shapes"), py::arg("wall_distance"), py::arg("wall_gradient"),
          py::arg("wall_spacing"), py::arg("box"), py::arg("periodic"), py::arg("exact_below"),
          py::arg("region"), py::arg("nearest_solid"), py::arg("agrid"))
      .def(
          "set_shapes", [](Packing& p, const py::list& shapes) { p.shapes = shapes_from(shapes); },
          py::arg("shapes"), "Replaces the cell shapes (the walls stay).")
      .def(
          "wall_distance",
          [](const Packing& p, const Array& points) {
            if (points.ndim() != 2 || points.shape(1) != 3) {
              throw ParameterError("packing: points: an (n, 3) array is needed");
            }
            const auto n = static_cast<std::size_t>(points.shape(0));
            std::vector<double> out(n);
            for (std::size_t i = 0; i < n; ++i) {
              out[i] = p.walls.distance_at(
                  {points.data()[3 * i], points.data()[3 * i + 1], points.data()[3 * i + 2]});
            }
            return to_numpy<1>(out, {static_cast<py::ssize_t>(n)});
          },
          py::arg("points"), "The walls' signed distance at points (exact near the walls).")
      .def(
          "pushes",
          [](const Packing& p, const std::vector<int>& kinds, const Array& centres,
             const Array& rotations, const std::vector<double>& scales, double gap,
             const std::vector<std::int64_t>& pairs, std::size_t fixed_from) {
            const auto pushes =
                suspensions::packing_pushes(p.shapes, p.walls, kinds, flat(centres),
                                            flat(rotations), scales, gap, pairs, fixed_from);
            const auto n = static_cast<py::ssize_t>(kinds.size());
            return py::make_tuple(to_numpy<2>(pushes.translation, {n, 3}),
                                  to_numpy<2>(pushes.rotation, {n, 3}), pushes.deepest);
          },
          py::arg("kinds"), py::arg("centres"), py::arg("rotations"), py::arg("scales"),
          py::arg("gap"), py::arg("pairs"), py::arg("fixed_from"),
          "(translation (N, 3), rotation vectors (N, 3), deepest violation) of one sweep.");
}

} // namespace cortexflow::bindings
