#pragma once
// Typed errors of cortexflow. The Python bindings map ParameterError to ValueError and
// SimulationError to RuntimeError (DESIGN.md section 9), so every message must say what to
// change: the parameter, its value and the allowed range.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cortexflow {

/// A parameter out of its allowed range; raised at construction or configuration time.
class ParameterError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// A simulation that cannot go on (instability, non-finite state); raised while running.
class SimulationError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Formats a value for an error message with enough digits to be recognised.
template <class T> std::string format_value(const T& value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

/// Throws ParameterError("<owner>: <name> = <value> ...; allowed: <allowed>").
template <class T>
[[noreturn]] void throw_parameter_error(std::string_view owner, std::string_view name,
                                        const T& value, std::string_view allowed) {
  std::ostringstream out;
  out << owner << ": " << name << " = " << format_value(value)
      << " is not allowed; allowed: " << allowed;
  throw ParameterError(out.str());
}

inline void require_finite(std::string_view owner, std::string_view name, double value) {
  if (!std::isfinite(value)) {
    throw_parameter_error(owner, name, value, "a finite number");
  }
}

inline void require_positive(std::string_view owner, std::string_view name, double value) {
  require_finite(owner, name, value);
  if (!(value > 0.0)) {
    throw_parameter_error(owner, name, value, "a finite number > 0");
  }
}

} // namespace cortexflow
