#pragma once
// User parameters of the LB fluid, in the units of the simulation (not lattice units), and
// their conversion to lattice units (lattice spacing agrid, LB time step tau, mass unit
// density * agrid^3 so that lattice densities equal physical ones). Validated once, on
// construction.

#include "lb/collision.hpp"

#include "lb/mrt_basis.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace cortexflow::lb {

struct LBParameters {
  double agrid = 1.0;
  double tau = 1.0;
  double density = 1.0;
  /// Sets the shear relaxation; 1/6 agrid^2/tau when neither it nor gamma_shear is given.
  std::optional<double> kinematic_viscosity;
  std::string collision = "trt";
  double magic_parameter = 3.0 / 16.0;
  std::array<double, 3> ext_force_density = {0.0, 0.0, 0.0};
  // MRT only: gamma = 1 - omega per group of modes (ESPResSo's convention); unset means the
  // documented default (see LBUnits).
  std::optional<double> gamma_shear;
  std::optional<double> gamma_bulk;
  std::optional<double> gamma_odd;
  std::optional<double> gamma_even;
  /// Thermal energy (simulation units); > 0 switches on the fluctuations (MRT only).
  double kT = 0.0;
  /// Seed of the noise; unset: the system's seed.
  std::optional<std::uint64_t> seed;
  /// Floating-point type of the populations and kernels: "double" or "single".
  std::string precision = "double";
};

/// Validated parameters with the derived lattice quantities.
class LBUnits {
public:
  /// Throws ParameterError naming the offending parameter and its allowed range.
  explicit LBUnits(const LBParameters& parameters);

  [[nodiscard]] const LBParameters& parameters() const { return parameters_; }
  [[nodiscard]] CollisionModel collision_model() const { return model_; }
  /// Lattice kinematic viscosity nu tau / agrid^2.
  [[nodiscard]] double lattice_viscosity() const { return lattice_viscosity_; }
  /// Lattice relaxation time tau_lb = nu_lb / c_s^2 + 1/2 (> 1/2 for nu > 0).
  [[nodiscard]] double relaxation_time() const { return relaxation_time_; }
  [[nodiscard]] const RelaxationRates& rates() const { return rates_; }
  [[nodiscard]] double kinematic_viscosity() const { return kinematic_viscosity_; }
  /// Bulk viscosity in simulation units: (2/9)(1/omega_bulk - 1/2) agrid^2/tau for MRT
  /// (Duenweg, Schiller & Ladd 2007), and the same with omega_bulk = omega_shear for BGK/TRT.
  [[nodiscard]] double bulk_viscosity() const;
  [[nodiscard]] bool thermal() const { return parameters_.kT > 0.0; }
  [[nodiscard]] bool single_precision() const { return parameters_.precision == "single"; }
  /// Noise amplitude sqrt(mu b_k (1 - gamma_k^2)) of every mode, mu = kT / c_s^2 in lattice
  /// units (kT tau^2 / agrid^5); zero for the conserved modes and when kT = 0.
  [[nodiscard]] std::array<double, mrt::modes> noise_amplitudes() const;
  /// Conversion factors: lattice value = physical value * factor.
  [[nodiscard]] double velocity_to_lattice() const { return parameters_.tau / parameters_.agrid; }
  [[nodiscard]] double force_density_to_lattice() const {
    return parameters_.tau * parameters_.tau / parameters_.agrid;
  }
  [[nodiscard]] double node_volume() const {
    return parameters_.agrid * parameters_.agrid * parameters_.agrid;
  }

private:
  LBParameters parameters_;
  CollisionModel model_ = CollisionModel::trt;
  double kinematic_viscosity_ = 0.0;
  double lattice_viscosity_ = 0.0;
  double relaxation_time_ = 0.0;
  RelaxationRates rates_;
};

} // namespace cortexflow::lb
