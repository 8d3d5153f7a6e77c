// Bindings of core/analysis: the Rayleigh-Plateau dispersion relations
// (cortexflow.analysis.rayleigh_plateau wraps them with NumPy in, NumPy out).

#include "bindings.hpp"

#include "analysis/rayleigh_plateau.hpp"

#include <pybind11/complex.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace cortexflow::bindings {

void bind_analysis(py::module_& module) {
  auto sub = module.def_submodule("analysis", "Analysis kernels of the engine core");
  sub.def(
      "rayleigh_plateau_growth_rates",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& wavenumbers,
         double radius, double viscosity, double viscosity_ratio, double axial_tension,
         double azimuthal_tension, double shear_modulus, double area_dilation,
         double bending_modulus, bool tangential_stress) {
        analysis::InterfaceParameters p;
        p.radius = radius;
        p.viscosity = viscosity;
        p.viscosity_ratio = viscosity_ratio;
        p.axial_tension = axial_tension;
        p.azimuthal_tension = azimuthal_tension;
        p.shear_modulus = shear_modulus;
        p.area_dilation = area_dilation;
        p.bending_modulus = bending_modulus;
        p.tangential_stress = tangential_stress;
        analysis::validate(p);
        py::array_t<std::complex<double>> out(wavenumbers.size());
        auto* o = out.mutable_data();
        const auto* k = wavenumbers.data();
        for (py::ssize_t i = 0; i < wavenumbers.size(); ++i) {
          o[i] = analysis::growth_rate(k[i], p);
        }
        return out;
      },
      py::arg("wavenumbers"), py::arg("radius"), py::arg("viscosity"), py::arg("viscosity_ratio"),
      py::arg("axial_tension"), py::arg("azimuthal_tension"), py::arg("shear_modulus"),
      py::arg("area_dilation"), py::arg("bending_modulus"), py::arg("tangential_stress"));
  sub.def(
      "rayleigh_plateau_inviscid",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& wavenumbers,
         double radius, double density, double axial_tension, double azimuthal_tension) {
        py::array_t<double> out(wavenumbers.size());
        auto* o = out.mutable_data();
        const auto* k = wavenumbers.data();
        for (py::ssize_t i = 0; i < wavenumbers.size(); ++i) {
          o[i] = analysis::inviscid_growth_rate(k[i], radius, density, axial_tension,
                                                azimuthal_tension);
        }
        return out;
      },
      py::arg("wavenumbers"), py::arg("radius"), py::arg("density"), py::arg("axial_tension"),
      py::arg("azimuthal_tension"));
}

} // namespace cortexflow::bindings
