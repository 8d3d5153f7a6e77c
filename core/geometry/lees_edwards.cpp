#include "geometry/lees_edwards.hpp"

#include "utils/errors.hpp"

namespace cortexflow::geometry {

void LeesEdwardsProtocol::validate() const {
  const std::array<std::pair<const char*, double>, 5> values = {
      {{"initial_pos_offset", initial_offset},
       {"shear_velocity", shear_velocity},
       {"amplitude", amplitude},
       {"omega", omega},
       {"time_0", time_0}}};
  for (const auto& [name, value] : values) {
    if (!std::isfinite(value)) {
      throw_parameter_error("lees_edwards", name, value, "a finite number");
    }
  }
  if (omega < 0.0) {
    throw_parameter_error("lees_edwards", "omega", omega, ">= 0");
  }
}

int axis_index(const std::string& name, const char* parameter) {
  if (name == "x") {
    return 0;
  }
  if (name == "y") {
    return 1;
  }
  if (name == "z") {
    return 2;
  }
  throw ParameterError(std::string("lees_edwards: ") + parameter + " = '" + name +
                       "' is not an axis; allowed: 'x', 'y' or 'z'");
}

} // namespace cortexflow::geometry
