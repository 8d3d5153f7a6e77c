#include "lb/lb_parameters.hpp"

#include "utils/errors.hpp"

#include <sstream>

namespace cortexflow::lb {

LBUnits::LBUnits(const LBParameters& parameters) : parameters_(parameters) {
  constexpr std::string_view owner = "LBFluid";
  require_positive(owner, "agrid", parameters_.agrid);
  require_positive(owner, "tau", parameters_.tau);
  require_positive(owner, "density", parameters_.density);
  require_finite(owner, "kinematic_viscosity", parameters_.kinematic_viscosity);
  lattice_viscosity_ =
      parameters_.kinematic_viscosity * parameters_.tau / (parameters_.agrid * parameters_.agrid);
  relaxation_time_ = 3.0 * lattice_viscosity_ + 0.5;
  if (!(parameters_.kinematic_viscosity > 0.0) || !(relaxation_time_ > 0.5)) {
    std::ostringstream allowed;
    allowed.precision(12);
    allowed << "a finite number > 0: it gives the LB relaxation time 3 nu tau / agrid^2 + 1/2 = "
            << relaxation_time_ << ", which must exceed 1/2";
    throw_parameter_error(owner, "kinematic_viscosity", parameters_.kinematic_viscosity,
                          allowed.str());
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    require_finite(owner, "ext_force_density[" + std::to_string(axis) + "]",
                   parameters_.ext_force_density[axis]);
  }
  if (parameters_.collision == "bgk") {
    model_ = CollisionModel::bgk;
  } else if (parameters_.collision == "trt") {
    model_ = CollisionModel::trt;
  } else {
    throw_parameter_error(owner, "collision", "'" + parameters_.collision + "'",
                          "one of 'bgk', 'trt'");
  }
  require_positive(owner, "magic_parameter", parameters_.magic_parameter);
}

} // namespace cortexflow::lb
