#include "lb/lb_parameters.hpp"

#include "utils/errors.hpp"

#include <cmath>
#include <sstream>

namespace cortexflow::lb {

namespace {

constexpr std::string_view owner = "LBFluid";

/// gamma = 1 - omega must give a relaxation rate omega in (0, 2).
double checked_gamma(std::string_view name, double gamma) {
  require_finite(owner, name, gamma);
  if (!(gamma > -1.0 && gamma < 1.0)) {
    throw_parameter_error(owner, name, gamma,
                          std::string("-1 < ") + std::string(name) +
                              " < 1 (the relaxation rate 1 - gamma must lie in (0, 2))");
  }
  return gamma;
}

} // namespace

LBUnits::LBUnits(const LBParameters& parameters) : parameters_(parameters) {
  require_positive(owner, "agrid", parameters_.agrid);
  require_positive(owner, "tau", parameters_.tau);
  require_positive(owner, "density", parameters_.density);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    require_finite(owner, "ext_force_density[" + std::to_string(axis) + "]",
                   parameters_.ext_force_density[axis]);
  }
  if (parameters_.collision == "bgk") {
    model_ = CollisionModel::bgk;
  } else if (parameters_.collision == "trt") {
    model_ = CollisionModel::trt;
  } else if (parameters_.collision == "mrt") {
    model_ = CollisionModel::mrt;
  } else {
    throw_parameter_error(owner, "collision", "'" + parameters_.collision + "'",
                          "one of 'bgk', 'trt', 'mrt'");
  }
  require_positive(owner, "magic_parameter", parameters_.magic_parameter);
  if (parameters_.precision != "double" && parameters_.precision != "single") {
    throw_parameter_error(owner, "precision", "'" + parameters_.precision + "'",
                          "one of 'double', 'single'");
  }
  if (model_ != CollisionModel::mrt) {
    for (const auto& [name, value] : {std::pair{"gamma_shear", parameters_.gamma_shear},
                                      std::pair{"gamma_bulk", parameters_.gamma_bulk},
                                      std::pair{"gamma_odd", parameters_.gamma_odd},
                                      std::pair{"gamma_even", parameters_.gamma_even}}) {
      if (value) {
        throw_parameter_error(owner, name, *value,
                              "only with collision='mrt' (BGK and TRT take kinematic_viscosity "
                              "and magic_parameter)");
      }
    }
  }

  const double lattice_per_physical = parameters_.tau / (parameters_.agrid * parameters_.agrid);
  if (parameters_.gamma_shear && !parameters_.kinematic_viscosity) {
    // The viscosity follows from gamma_shear: nu_lb = (1/omega - 1/2) / 3.
    const double omega = 1.0 - checked_gamma("gamma_shear", *parameters_.gamma_shear);
    kinematic_viscosity_ = (1.0 / omega - 0.5) / 3.0 / lattice_per_physical;
  } else {
    kinematic_viscosity_ =
        parameters_.kinematic_viscosity.value_or(1.0 / 6.0 / lattice_per_physical);
  }
  require_finite(owner, "kinematic_viscosity", kinematic_viscosity_);
  lattice_viscosity_ = kinematic_viscosity_ * lattice_per_physical;
  relaxation_time_ = 3.0 * lattice_viscosity_ + 0.5;
  if (!(kinematic_viscosity_ > 0.0) || !(relaxation_time_ > 0.5)) {
    std::ostringstream allowed;
    allowed.precision(12);
    allowed << "a finite number > 0: it gives the LB relaxation time 3 nu tau / agrid^2 + 1/2 = "
            << relaxation_time_ << ", which must exceed 1/2";
    throw_parameter_error(owner, "kinematic_viscosity", kinematic_viscosity_, allowed.str());
  }
  rates_ = relaxation_rates(model_, relaxation_time_, parameters_.magic_parameter);
  // MRT defaults: shear from the viscosity; odd kinetic modes from the magic parameter, as
  // TRT's odd rate (Lambda = 3/16 puts halfway bounce-back walls exactly halfway); bulk as
  // shear (bulk viscosity 2/3 of the kinematic one), which keeps Couette flow exact at moving
  // walls (with omega_bulk = 1 the wall term leaves an O(u_w^2) density error: 2.5e-6 of the
  // profile at u_w = 0.02, measured); even kinetic modes relaxed fully in one step (gamma = 0,
  // omega = 1), the most strongly damped and so the most stable choice at small viscosity (as
  // ESPResSo's gamma_even = 0).
  rates_.gamma_shear = 1.0 - rates_.omega_even;
  if (parameters_.gamma_shear) {
    const double given = checked_gamma("gamma_shear", *parameters_.gamma_shear);
    if (std::abs(given - rates_.gamma_shear) > 1e-12) {
      std::ostringstream allowed;
      allowed.precision(15);
      allowed << "the value that kinematic_viscosity = " << kinematic_viscosity_ << " gives, "
              << rates_.gamma_shear << " (pass one of the two)";
      throw_parameter_error(owner, "gamma_shear", given, allowed.str());
    }
  }
  rates_.gamma_odd = parameters_.gamma_odd ? checked_gamma("gamma_odd", *parameters_.gamma_odd)
                                           : 1.0 - rates_.omega_odd;
  rates_.gamma_bulk = parameters_.gamma_bulk ? checked_gamma("gamma_bulk", *parameters_.gamma_bulk)
                                             : rates_.gamma_shear;
  rates_.gamma_even =
      parameters_.gamma_even ? checked_gamma("gamma_even", *parameters_.gamma_even) : 0.0;
  parameters_.kinematic_viscosity = kinematic_viscosity_;
  require_finite(owner, "kT", parameters_.kT);
  if (parameters_.kT < 0.0) {
    throw_parameter_error(owner, "kT", parameters_.kT, "kT >= 0 (0 switches the noise off)");
  }
  if (parameters_.kT > 0.0 && model_ != CollisionModel::mrt) {
    throw_parameter_error(owner, "kT", parameters_.kT,
                          "0 with collision='" + parameters_.collision +
                              "'; thermal fluctuations need collision='mrt'");
  }
}

std::array<double, mrt::modes> LBUnits::noise_amplitudes() const {
  std::array<double, mrt::modes> amplitude{};
  const double a = parameters_.agrid;
  const double thermal_energy_lattice =
      parameters_.kT * parameters_.tau * parameters_.tau / (a * a * a * a * a);
  const double mu = 3.0 * thermal_energy_lattice; // kT / c_s^2
  for (int k = 4; k < mrt::modes; ++k) {
    const double gamma = k <= 4    ? rates_.gamma_bulk
                         : k <= 9  ? rates_.gamma_shear
                         : k <= 15 ? rates_.gamma_odd
                                   : rates_.gamma_even;
    amplitude[static_cast<std::size_t>(k)] = std::sqrt(mu * mrt::norm(k) * (1.0 - gamma * gamma));
  }
  return amplitude;
}

double LBUnits::bulk_viscosity() const {
  const double omega_bulk =
      model_ == CollisionModel::mrt ? 1.0 - rates_.gamma_bulk : rates_.omega_even;
  const double lattice = 2.0 / 9.0 * (1.0 / omega_bulk - 0.5);
  return lattice * parameters_.agrid * parameters_.agrid / parameters_.tau;
}

} // namespace cortexflow::lb
