#pragma once
// The orthogonal moment basis of the D3Q19 multiple-relaxation-time collision (Duenweg,
// Schiller & Ladd, PRE 76, 036704 (2007), table I; the basis ESPResSo uses). Mode k of a
// population set f is m_k = sum_i e_k(c_i) f_i with the polynomials
//   0: 1                      mass
//   1-3: c_x, c_y, c_z        momentum
//   4: c^2 - 1                bulk stress (trace)
//   5: 3 c_x^2 - c^2, 6: c_y^2 - c_z^2, 7-9: c_x c_y, c_y c_z, c_x c_z   shear stress
//   10-12: (3 c^2 - 5) c_a    odd kinetic (energy flux)
//   13-15: (c_y^2 - c_z^2) c_x, (c_z^2 - c_x^2) c_y, (c_x^2 - c_y^2) c_z   odd kinetic
//   16: 3 c^4 - 6 c^2 + 1     even kinetic
//   17: (2 c^2 - 3)(3 c_x^2 - c^2), 18: (2 c^2 - 3)(c_y^2 - c_z^2)          even kinetic
// They are orthogonal with the lattice weights, sum_i w_i e_k e_l = b_k delta_kl, so the
// inverse transform is f_i = w_i sum_k e_k(c_i) m_k / b_k (tested in test_mrt_basis.cpp).

#include "lb/d3q19.hpp"

namespace cortexflow::lb::mrt {

inline constexpr int modes = 19;

/// e_k(c_i), an integer for every mode and direction.
constexpr int basis(int k, int i) {
  const int x = d3q19::c[static_cast<std::size_t>(i)][0];
  const int y = d3q19::c[static_cast<std::size_t>(i)][1];
  const int z = d3q19::c[static_cast<std::size_t>(i)][2];
  const int c2 = x * x + y * y + z * z;
  switch (k) {
  case 0:
    return 1;
  case 1:
    return x;
  case 2:
    return y;
  case 3:
    return z;
  case 4:
    return c2 - 1;
  case 5:
    return 3 * x * x - c2;
  case 6:
    return y * y - z * z;
  case 7:
    return x * y;
  case 8:
    return y * z;
  case 9:
    return x * z;
  case 10:
    return (3 * c2 - 5) * x;
  case 11:
    return (3 * c2 - 5) * y;
  case 12:
    return (3 * c2 - 5) * z;
  case 13:
    return (y * y - z * z) * x;
  case 14:
    return (z * z - x * x) * y;
  case 15:
    return (x * x - y * y) * z;
  case 16:
    return 3 * c2 * c2 - 6 * c2 + 1;
  case 17:
    return (2 * c2 - 3) * (3 * x * x - c2);
  default:
    return (2 * c2 - 3) * (y * y - z * z);
  }
}

/// b_k = sum_i w_i e_k(c_i)^2.
constexpr double norm(int k) {
  double sum = 0.0;
  for (int i = 0; i < d3q19::q; ++i) {
    sum += d3q19::w[static_cast<std::size_t>(i)] * basis(k, i) * basis(k, i);
  }
  return sum;
}

/// Whether mode k is odd in c (momentum and odd kinetic modes).
constexpr bool is_odd(int k) {
  return (k >= 1 && k <= 3) || (k >= 10 && k <= 15);
}

} // namespace cortexflow::lb::mrt
