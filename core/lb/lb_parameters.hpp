#pragma once
// User parameters of the LB fluid, in the units of the simulation (not lattice units), and
// their conversion to lattice units (lattice spacing agrid, LB time step tau, mass unit
// density * agrid^3 so that lattice densities equal physical ones). Validated once, on
// construction.

#include "lb/collision.hpp"

#include <array>
#include <string>

namespace cortexflow::lb {

struct LBParameters {
  double agrid = 1.0;
  double tau = 1.0;
  double density = 1.0;
  double kinematic_viscosity = 1.0 / 6.0;
  std::string collision = "trt";
  double magic_parameter = 3.0 / 16.0;
  std::array<double, 3> ext_force_density = {0.0, 0.0, 0.0};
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
  [[nodiscard]] RelaxationRates rates() const {
    return relaxation_rates(model_, relaxation_time_, parameters_.magic_parameter);
  }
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
  double lattice_viscosity_ = 0.0;
  double relaxation_time_ = 0.0;
};

} // namespace cortexflow::lb
