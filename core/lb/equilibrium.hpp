#pragma once
// Second-order D3Q19 equilibrium (Krueger et al. 2017, eq. 3.54):
//   f_i^eq = w_i rho (1 + c_i.u / c_s^2 + (c_i.u)^2 / (2 c_s^4) - u^2 / (2 c_s^2)).
// Its moments are rho, rho u and rho c_s^2 I + rho u u (tested in test_d3q19.cpp).

#include "lb/d3q19.hpp"

#include <array>

namespace cortexflow::lb {

inline std::array<double, d3q19::q> equilibrium(double rho, const std::array<double, 3>& u) {
  const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  std::array<double, d3q19::q> f{};
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto& c = d3q19::c[i];
    const double cu = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
    f[i] = d3q19::w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * usq);
  }
  return f;
}

} // namespace cortexflow::lb
