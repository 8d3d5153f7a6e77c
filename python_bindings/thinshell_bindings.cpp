// Bindings of core/thinshell and the interactions built on it: cf.interactions.ActiveStress and
// the per-node geometry of a cell (cell.geometry()).

#include "bindings.hpp"

#include "interactions/active_stress.hpp"
#include "membrane/cell.hpp"
#include "thinshell/parabolic_fit.hpp"
#include "utils/errors.hpp"

#include <pybind11/stl.h>

#include <cmath>

namespace py = pybind11;

namespace cortexflow::bindings {

namespace {

using interactions::ActiveStress;
using interactions::TensionSpec;
using thinshell::Vec3;

constexpr const char* allowed_tension =
    "a number, one number per node (an array of shape (N,)) or a callable taking the node "
    "positions (N, 3) and returning (N,)";

std::string shape_of(const py::array& array) {
  std::string out = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) {
    out.append(d > 0 ? ", " : "").append(std::to_string(array.shape(d)));
  }
  return out.append(")");
}

std::vector<double> one_dimensional(const py::object& value, const std::string& name) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!array) {
    throw_parameter_error("ActiveStress", name, std::string(py::str(py::repr(value))),
                          allowed_tension);
  }
  if (array.ndim() != 1) {
    throw_parameter_error("ActiveStress", name + " shape", shape_of(array),
                          "(N,): one value per node");
  }
  return {array.data(), array.data() + array.size()};
}

TensionSpec to_spec(const py::object& value, const std::string& name) {
  TensionSpec spec;
  if (py::isinstance<py::bool_>(value)) {
    throw_parameter_error("ActiveStress", name, std::string(py::str(value)), allowed_tension);
  }
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value)) {
    spec.kind = TensionSpec::Kind::constant;
    spec.value = value.cast<double>();
    return spec;
  }
  if (PyCallable_Check(value.ptr()) != 0) {
    spec.kind = TensionSpec::Kind::profile;
    spec.description = "profile " + std::string(py::str(py::repr(value)));
    // Called from cell.add and set_tension, which hold the GIL.
    spec.profile = [value, name](const interactions::NodeArrays& positions) {
      // Held already from cell.add and set_tension; a profile on the current shape is called
      // from inside integrator.run, which releases it.
      const py::gil_scoped_acquire gil;
      const py::object result = value(node_arrays_to_numpy(positions));
      return one_dimensional(result, name + " profile result");
    };
    return spec;
  }
  spec.kind = TensionSpec::Kind::per_node;
  spec.values = one_dimensional(value, name);
  return spec;
}

std::optional<Vec3> to_axis(const py::object& axis) {
  if (axis.is_none()) {
    return std::nullopt;
  }
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(axis);
  if (!a || a.ndim() != 1 || a.size() != 3) {
    throw_parameter_error("ActiveStress", "axis", std::string(py::str(py::repr(axis))),
                          "three numbers, not all zero");
  }
  return Vec3{a.data()[0], a.data()[1], a.data()[2]};
}

std::vector<Vec3> to_director(const py::object& director) {
  if (director.is_none()) {
    return {};
  }
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(director);
  if (!d || d.ndim() != 2 || d.shape(1) != 3) {
    throw_parameter_error("ActiveStress", "director shape", d ? shape_of(d) : std::string("?"),
                          "(N, 3): one tangent vector per node");
  }
  std::vector<Vec3> out(static_cast<std::size_t>(d.shape(0)));
  std::copy_n(d.data(), 3 * out.size(), out.front().data());
  return out;
}

py::array_t<double> vectors_to_numpy(const std::vector<Vec3>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  std::copy_n(v.front().data(), 3 * v.size(), out.mutable_data());
  return out;
}

py::dict cell_geometry(const membrane::Cell& cell, const std::string& stencil, int fit_order) {
  const thinshell::FitStencils stencils(cell.mesh(), thinshell::parse_stencil("Cell", stencil),
                                        fit_order, "Cell.geometry");
  thinshell::SurfaceGeometry g;
  thinshell::fit_geometry(cell.mesh(), cell.positions(), stencils, thinshell::FitOptions{}, g);
  const std::size_t n = g.size();
  py::array_t<double> curvatures({static_cast<py::ssize_t>(n), py::ssize_t{2}});
  py::array_t<double> directions({static_cast<py::ssize_t>(n), py::ssize_t{2}, py::ssize_t{3}});
  py::array_t<int> stencil_size(static_cast<py::ssize_t>(n));
  auto* c = curvatures.mutable_data();
  auto* e = directions.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    // Principal curvatures c1 >= c2 and directions of the 2x2 curvature tensor in (t1, t2).
    const double mean = 0.5 * (g.c11[i] + g.c22[i]);
    const double half_difference = 0.5 * (g.c11[i] - g.c22[i]);
    const double radius = std::hypot(half_difference, g.c12[i]);
    c[2 * i] = mean + radius;
    c[2 * i + 1] = mean - radius;
    const double angle = 0.5 * std::atan2(2.0 * g.c12[i], g.c11[i] - g.c22[i]);
    for (std::size_t k = 0; k < 3; ++k) {
      e[6 * i + k] = std::cos(angle) * g.tangent1[i][k] + std::sin(angle) * g.tangent2[i][k];
      e[6 * i + 3 + k] = -std::sin(angle) * g.tangent1[i][k] + std::cos(angle) * g.tangent2[i][k];
    }
    stencil_size.mutable_data()[i] = g.offsets[i + 1] - g.offsets[i];
  }
  py::array_t<double> curvature_tensor(
      {static_cast<py::ssize_t>(n), py::ssize_t{3}, py::ssize_t{3}});
  auto* ct = curvature_tensor.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t1 = g.tangent1[i];
    const auto& t2 = g.tangent2[i];
    for (std::size_t u = 0; u < 3; ++u) {
      for (std::size_t v = 0; v < 3; ++v) {
        ct[9 * i + 3 * u + v] = g.c11[i] * t1[u] * t1[v] +
                                g.c12[i] * (t1[u] * t2[v] + t2[u] * t1[v]) +
                                g.c22[i] * t2[u] * t2[v];
      }
    }
  }
  py::dict out;
  out["normal"] = vectors_to_numpy(g.normal);
  out["curvature_tensor"] = curvature_tensor;
  out["mean_curvature"] = to_numpy<1>(g.mean_curvature, {static_cast<py::ssize_t>(n)});
  out["gaussian_curvature"] = to_numpy<1>(g.gaussian_curvature, {static_cast<py::ssize_t>(n)});
  out["principal_curvatures"] = curvatures;
  out["principal_directions"] = directions;
  out["node_area"] = to_numpy<1>(g.area, {static_cast<py::ssize_t>(n)});
  out["condition_number"] = to_numpy<1>(g.condition, {static_cast<py::ssize_t>(n)});
  std::vector<double> iterations(g.iterations.begin(), g.iterations.end());
  out["fit_iterations"] = to_numpy<1>(iterations, {static_cast<py::ssize_t>(n)});
  out["stencil_size"] = stencil_size;
  return out;
}

/// The fit of `cell` at its current positions for a nodal field's derivatives.
thinshell::SurfaceGeometry fitted(const membrane::Cell& cell, const std::string& stencil,
                                  int fit_order, const char* owner) {
  const thinshell::FitStencils stencils(cell.mesh(), thinshell::parse_stencil(owner, stencil),
                                        fit_order, owner);
  thinshell::SurfaceGeometry g;
  thinshell::fit_geometry(cell.mesh(), cell.positions(), stencils, thinshell::FitOptions{}, g);
  return g;
}

std::vector<double> nodal_field(const membrane::Cell& cell, const py::array& field,
                                const char* owner) {
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(field);
  if (!values || values.ndim() != 1 ||
      static_cast<std::size_t>(values.size()) != cell.node_count()) {
    throw_parameter_error(owner, "field shape", values ? shape_of(values) : std::string("?"),
                          "(" + std::to_string(cell.node_count()) + ",): one value per node");
  }
  std::vector<double> out(values.data(), values.data() + values.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) {
      throw_parameter_error(owner, "field[" + std::to_string(i) + "]", out[i], "finite numbers");
    }
  }
  return out;
}

} // namespace

void bind_thinshell(py::module_& module) {
  auto sub = module.attr("interactions").cast<py::module_>();
  py::class_<ActiveStress, interactions::Interaction, std::shared_ptr<ActiveStress>>(
      sub, "ActiveStress",
      "Active surface stress of the cortex (Bächer & Gekle 2019): isotropic tension=zeta, or "
      "axial=zeta_1, azimuthal=zeta_2 along axis= or a per-node director=; force from the "
      "thin-shell balance on the parabolic-fit geometry.")
      .def(py::init([](const py::object& tension, const py::object& axial,
                       const py::object& azimuthal, const py::object& axis,
                       const py::object& director, const std::string& stencil, int fit_order,
                       const std::string& profile_on) {
             const bool isotropic = !tension.is_none();
             const bool anisotropic = !axial.is_none() || !azimuthal.is_none();
             if (isotropic == anisotropic) {
               throw ParameterError("ActiveStress: give tension= (isotropic) or both axial= and "
                                    "azimuthal= (anisotropic)");
             }
             if (anisotropic && (axial.is_none() || azimuthal.is_none())) {
               throw ParameterError("ActiveStress: anisotropic tension needs both axial= and "
                                    "azimuthal=");
             }
             if (isotropic) {
               return std::make_shared<ActiveStress>(to_spec(tension, "tension"), TensionSpec{},
                                                     false, to_axis(axis), to_director(director),
                                                     stencil, fit_order, profile_on);
             }
             return std::make_shared<ActiveStress>(
                 to_spec(axial, "axial"), to_spec(azimuthal, "azimuthal"), true, to_axis(axis),
                 to_director(director), stencil, fit_order);
           }),
           py::kw_only(), py::arg("tension") = py::none(), py::arg("axial") = py::none(),
           py::arg("azimuthal") = py::none(), py::arg("axis") = py::none(),
           py::arg("director") = py::none(), py::arg("stencil") = "auto", py::arg("fit_order") = 2,
           py::arg("profile_on") = "reference")
      .def_property_readonly("anisotropic", &ActiveStress::anisotropic)
      .def(
          "set_tension",
          [](ActiveStress& self, const py::object& tension, const py::object& axial,
             const py::object& azimuthal) {
            if (self.anisotropic()) {
              if (!tension.is_none() || axial.is_none() || azimuthal.is_none()) {
                throw ParameterError("ActiveStress.set_tension: this stress is anisotropic; "
                                     "give axial= and azimuthal=");
              }
              self.set_tension(to_spec(axial, "axial"), to_spec(azimuthal, "azimuthal"));
            } else {
              if (tension.is_none() || !axial.is_none() || !azimuthal.is_none()) {
                throw ParameterError("ActiveStress.set_tension: this stress is isotropic; give "
                                     "tension=");
              }
              self.set_tension(to_spec(tension, "tension"), TensionSpec{});
            }
          },
          py::arg("tension") = py::none(), py::kw_only(), py::arg("axial") = py::none(),
          py::arg("azimuthal") = py::none(),
          "New tensions for every cell that uses this stress (between runs).");

  module.attr("Cell")
      .cast<py::class_<membrane::Cell, std::shared_ptr<membrane::Cell>>>()
      .def("geometry", &cell_geometry, py::kw_only(), py::arg("stencil") = "auto",
           py::arg("fit_order") = 2,
           "Per-node thin-shell geometry by parabolic fitting (dict of arrays): normal (outward), "
           "mean_curvature (H > 0 on a sphere), gaussian_curvature, principal_curvatures (c1 >= "
           "c2), "
           "principal_directions (N, 2, 3), node_area (mixed Voronoi, sums to the area), "
           "condition_number, fit_iterations, stencil_size, curvature_tensor (N, 3, 3 Cartesian, "
           "tangential).")
      .def(
          "surface_gradient",
          [](const membrane::Cell& cell, const py::array& field, const std::string& stencil,
             int fit_order) {
            const auto f = nodal_field(cell, field, "Cell.surface_gradient");
            const auto g = fitted(cell, stencil, fit_order, "Cell.surface_gradient");
            std::vector<Vec3> out(g.size());
            for (std::size_t i = 0; i < g.size(); ++i) {
              const auto [dxi, deta] = g.gradient(i, f);
              for (std::size_t k = 0; k < 3; ++k) {
                out[i][k] = dxi * g.tangent1[i][k] + deta * g.tangent2[i][k];
              }
            }
            return vectors_to_numpy(out);
          },
          py::arg("field"), py::kw_only(), py::arg("stencil") = "auto", py::arg("fit_order") = 2,
          "Surface gradient (N, 3) of a nodal field (N,), fitted like the surface (tangential).")
      .def(
          "surface_laplacian",
          [](const membrane::Cell& cell, const py::array& field, const std::string& stencil,
             int fit_order) {
            const auto f = nodal_field(cell, field, "Cell.surface_laplacian");
            const auto g = fitted(cell, stencil, fit_order, "Cell.surface_laplacian");
            std::vector<double> out(g.size());
            for (std::size_t i = 0; i < g.size(); ++i) {
              out[i] = g.laplacian(i, f);
            }
            return to_numpy<1>(out, {static_cast<py::ssize_t>(out.size())});
          },
          py::arg("field"), py::kw_only(), py::arg("stencil") = "auto", py::arg("fit_order") = 2,
          "Laplace-Beltrami operator (N,) of a nodal field (N,) by the parabolic fit.");
}

} // namespace cortexflow::bindings
