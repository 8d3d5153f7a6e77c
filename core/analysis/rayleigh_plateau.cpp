#include "analysis/rayleigh_plateau.hpp"

#include "utils/errors.hpp"

#include <boost/math/special_functions/bessel.hpp>

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>

namespace cortexflow::analysis {

namespace {

using Complex = std::complex<double>;
constexpr double largest_kr = 500.0;

/// Refuses tensions of opposite sign (see validate() in the header) unless `negative_allowed`;
/// `when_allowed` tells the user what would allow them.
void require_tension_ratio(const char* owner, double tension_axial, double tension_azimuthal,
                           bool negative_allowed, std::string_view when_allowed) {
  if (tension_axial * tension_azimuthal < 0.0 && !negative_allowed) {
    throw_parameter_error(
        owner, "tension_axial / tension_azimuthal", tension_axial / tension_azimuthal,
        std::string("a ratio >= 0 (both tensions of one sign)") + std::string(when_allowed));
  }
}

/// Solves the 4 x 4 complex system a x = b by Gaussian elimination with partial pivoting.
std::array<Complex, 4> solve4(std::array<std::array<Complex, 4>, 4> a, std::array<Complex, 4> b) {
  for (std::size_t col = 0; col < 4; ++col) {
    std::size_t pivot = col;
    for (std::size_t row = col + 1; row < 4; ++row) {
      if (std::abs(a[row][col]) > std::abs(a[pivot][col])) {
        pivot = row;
      }
    }
    std::swap(a[col], a[pivot]);
    std::swap(b[col], b[pivot]);
    for (std::size_t row = col + 1; row < 4; ++row) {
      const Complex factor = a[row][col] / a[col][col];
      for (std::size_t k = col; k < 4; ++k) {
        a[row][k] -= factor * a[col][k];
      }
      b[row] -= factor * b[col];
    }
  }
  std::array<Complex, 4> x{};
  for (std::size_t row = 4; row-- > 0;) {
    Complex value = b[row];
    for (std::size_t k = row + 1; k < 4; ++k) {
      value -= a[row][k] * x[k];
    }
    x[row] = value / a[row][row];
  }
  return x;
}

/// Interface mobility G (u_r, u_z at r = R from unit f_n, f_z) for R = mu = 1 and kR = k.
std::array<std::array<Complex, 2>, 2> mobility(double k, double lambda) {
  using boost::math::cyl_bessel_i;
  using boost::math::cyl_bessel_k;
  const double i0 = cyl_bessel_i(0, k);
  const double i1 = cyl_bessel_i(1, k);
  const double k0 = cyl_bessel_k(0, k);
  const double k1 = cyl_bessel_k(1, k);
  const Complex j(0.0, 1.0);
  // physics-reference.md 4.2: rows u_r, u_z, sigma_rz, sigma_rr; columns a1, a2 (inner, the
  // stress rows times lambda), c1, c2 (outer).
  const std::array<std::array<Complex, 4>, 4> m = {{
      {-j * i1 * k, -j * i0 * k, -j * k1 * k, -j * k0 * k},
      {i0 * k, 2.0 * i0 + i1 * k, -k0 * k, 2.0 * k0 - k1 * k},
      {lambda * 2.0 * i1 * k * k, lambda * 2.0 * k * (i0 * k + i1), 2.0 * k1 * k * k,
       2.0 * k * (k0 * k - k1)},
      {lambda * 2.0 * j * k * (i1 - i0 * k), -lambda * 2.0 * j * i1 * k * k,
       2.0 * j * k * (k0 * k + k1), 2.0 * j * k1 * k * k},
  }};
  std::array<std::array<Complex, 2>, 2> g{};
  for (std::size_t column = 0; column < 2; ++column) {
    // Column 0: unit normal force; column 1: unit tangential force. With this table's sign of
    // the traction jump the velocity is minus the solution's (checked against the closed forms
    // for lambda = 1 and Tomotika's numbers, testsuite/python/test_rayleigh_plateau.py).
    const std::array<Complex, 4> rhs = {0.0, 0.0, column == 1 ? -1.0 : 0.0,
                                        column == 0 ? -1.0 : 0.0};
    const auto a = solve4(m, rhs);
    g[0][column] = j * k * (a[0] * i1 + a[1] * i0);
    g[1][column] = -(a[0] * k * i0 + a[1] * (2.0 * i0 + k * i1));
  }
  return g;
}

} // namespace

void validate(const InterfaceParameters& p) {
  const char* owner = "rayleigh_plateau";
  require_positive(owner, "radius", p.radius);
  require_positive(owner, "viscosity_inner", p.viscosity_inner);
  require_positive(owner, "viscosity_outer", p.viscosity_outer);
  require_finite(owner, "tension_axial", p.tension_axial);
  require_finite(owner, "tension_azimuthal", p.tension_azimuthal);
  require_tension_ratio(owner, p.tension_axial, p.tension_azimuthal, p.bending_modulus > 0.0,
                        "; a negative one only with bending_modulus > 0");
  for (const auto& [name, value] :
       {std::pair{"shear_modulus", p.shear_modulus}, std::pair{"area_dilation", p.area_dilation},
        std::pair{"bending_modulus", p.bending_modulus}}) {
    require_finite(owner, name, value);
    if (value < 0.0) {
      throw_parameter_error(owner, name, value, "a finite number >= 0");
    }
  }
}

Complex growth_rate(double wavenumber, const InterfaceParameters& p) {
  const double x = wavenumber * p.radius;
  if (!(x > 0.0) || !(x <= largest_kr)) {
    throw_parameter_error("rayleigh_plateau", "wavenumber * radius", x,
                          "0 < kR <= 500 (the Bessel functions overflow beyond)");
  }
  const auto g = mobility(x, p.viscosity_inner / p.viscosity_outer);
  const Complex j(0.0, 1.0);
  const double r = p.radius;
  // Nondimensional (R = mu = 1): forces per area in units of tension / R. Hooke's
  // Y' = Y / (1 - nu^2) = K_s + G_s = 2 G_s (1 + C) with K_s = G_s (1 + 2C), and
  // nu = (K_s - G_s) / (K_s + G_s) = C / (1 + C).
  const double stiffness = 2.0 * p.shear_modulus * (1.0 + p.area_dilation);
  const double nu = p.shear_modulus > 0.0 ? p.area_dilation / (1.0 + p.area_dilation) : 0.0;
  const double beta = p.bending_modulus / (r * r);
  const Complex knn = (p.tension_azimuthal - p.tension_axial * x * x) - stiffness -
                      beta * (x * x * x * x - 0.5 * x * x + 1.5);
  const Complex knz = -stiffness * nu * j * x;
  const Complex kzn =
      (p.tangential_stress ? (p.tension_axial - p.tension_azimuthal) * j * x : 0.0) +
      j * x * stiffness * nu;
  const Complex kzz = -x * x * stiffness;
  // sigma mu R = eigenvalues of G K (2 x 2).
  const Complex a = g[0][0] * knn + g[0][1] * kzn;
  const Complex b = g[0][0] * knz + g[0][1] * kzz;
  const Complex c = g[1][0] * knn + g[1][1] * kzn;
  const Complex d = g[1][0] * knz + g[1][1] * kzz;
  if (p.shear_modulus == 0.0) {
    // A fluid interface: no force resists a tangential displacement, so one eigenvalue is
    // zero (that neutral, tangential mode); the other is the growth rate, of either sign.
    return a / (p.viscosity_outer * r);
  }
  const Complex half_trace = 0.5 * (a + d);
  const Complex root = std::sqrt(half_trace * half_trace - (a * d - b * c));
  const Complex first = half_trace + root;
  const Complex second = half_trace - root;
  const Complex largest = first.real() >= second.real() ? first : second;
  return largest / (p.viscosity_outer * r);
}

double inviscid_growth_rate(double wavenumber, double radius, double density, double tension_axial,
                            double tension_azimuthal) {
  const char* owner = "rayleigh_plateau";
  require_positive(owner, "radius", radius);
  require_positive(owner, "density", density);
  require_finite(owner, "tension_axial", tension_axial);
  require_finite(owner, "tension_azimuthal", tension_azimuthal);
  require_tension_ratio(owner, tension_axial, tension_azimuthal, false, "");
  const double x = wavenumber * radius;
  if (!(x > 0.0) || !(x <= largest_kr)) {
    throw_parameter_error(owner, "wavenumber * radius", x, "0 < kR <= 500");
  }
  const double ratio = boost::math::cyl_bessel_i(1, x) / boost::math::cyl_bessel_i(0, x);
  const double squared = (tension_azimuthal - tension_axial * x * x) * x * ratio /
                         (density * radius * radius * radius);
  return squared > 0.0 ? std::sqrt(squared) : 0.0;
}

} // namespace cortexflow::analysis
