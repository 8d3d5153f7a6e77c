// Bindings of core/analysis: the Rayleigh-Plateau dispersion relations and the membranes'
// stresslet sum
// (cortexflow.analysis.rayleigh_plateau wraps them with NumPy in, NumPy out).

#include "bindings.hpp"

#include "analysis/fourier_amplitudes.hpp"
#include "analysis/particle_stress.hpp"
#include "analysis/rayleigh_plateau.hpp"

#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <span>

namespace py = pybind11;

namespace cortexflow::bindings {

void bind_analysis(py::module_& module) {
  auto sub = module.def_submodule("analysis", "Analysis kernels of the engine core");
  sub.def(
      "membrane_stresslet_sum",
      [](const std::vector<std::shared_ptr<membrane::Cell>>& cells) {
        const auto s = analysis::membrane_stresslet_sum(cells);
        py::array_t<double> out({3, 3});
        std::copy(s.begin(), s.end(), out.mutable_data());
        return out;
      },
      py::arg("cells"),
      "Sum of the cells' symmetrised stresslets -sum (x - c) F^T, (3, 3), with each cell's own "
      "forces evaluated at its current positions.");
  sub.def(
      "fourier_amplitudes",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& samples) {
        const auto amplitudes = analysis::fourier_amplitudes(
            std::span<const double>(samples.data(), static_cast<std::size_t>(samples.size())));
        return py::array_t<double>(static_cast<py::ssize_t>(amplitudes.size()), amplitudes.data());
      },
      py::arg("samples"),
      "Amplitudes a_m, m = 0 .. n/2, of r_j = a_0 + sum a_m cos(2 pi m j / n + phase) (FFTW).");
  sub.def(
      "rayleigh_plateau_growth_rates",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& wavenumbers,
         double radius, double viscosity_inner, double viscosity_outer, double tension_axial,
         double tension_azimuthal, double shear_modulus, double area_dilation,
         double bending_modulus, bool tangential_stress) {
        analysis::InterfaceParameters p;
        p.radius = radius;
        p.viscosity_inner = viscosity_inner;
        p.viscosity_outer = viscosity_outer;
        p.tension_axial = tension_axial;
        p.tension_azimuthal = tension_azimuthal;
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
      py::arg("wavenumbers"), py::arg("radius"), py::arg("viscosity_inner"),
      py::arg("viscosity_outer"), py::arg("tension_axial"), py::arg("tension_azimuthal"),
      py::arg("shear_modulus"), py::arg("area_dilation"), py::arg("bending_modulus"),
      py::arg("tangential_stress"));
  sub.def(
      "rayleigh_plateau_inviscid",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& wavenumbers,
         double radius, double density, double tension_axial, double tension_azimuthal) {
        py::array_t<double> out(wavenumbers.size());
        auto* o = out.mutable_data();
        const auto* k = wavenumbers.data();
        for (py::ssize_t i = 0; i < wavenumbers.size(); ++i) {
          o[i] = analysis::inviscid_growth_rate(k[i], radius, density, tension_axial,
                                                tension_azimuthal);
        }
        return out;
      },
      py::arg("wavenumbers"), py::arg("radius"), py::arg("density"), py::arg("tension_axial"),
      py::arg("tension_azimuthal"));
}

} // namespace cortexflow::bindings
