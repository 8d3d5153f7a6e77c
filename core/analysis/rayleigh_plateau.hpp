#pragma once
// Linear stability of a cylindrical interface in Stokes flow (the Rayleigh-Plateau instability;
// physics-reference.md sections 4.2 and 5.2): growth rate of the axisymmetric mode
// r = R + eps exp(ikz + sigma t) of a thread of radius R with inner viscosity lambda mu and
// outer mu, an interface with axial and azimuthal tensions tau_z, tau_phi, and optionally a
// Hookean (small-strain Skalak) in-plane elasticity and Helfrich bending.
//
// The fluid: Stokes stream functions inside (r I1(kr), r^2 I0(kr)) and outside (r K1(kr),
// r^2 K0(kr)), continuity of velocity and the jump of traction at r = R (the 4 x 4 system of
// physics-reference.md 4.2) give the interface mobility G (2 x 2: u_r, u_z from the force per
// area f_n, f_z on the fluid). The interface: forces linear in the displacement (xi_r, xi_z),
// f = K xi, with (x = kR)
//   tension:  K_nn += (tau_phi - tau_z x^2) / R^2,  K_zn += (tau_z - tau_phi) ik / R (the
//             tangential term of an anisotropic tension; switchable),
//   Hooke:    sigma_zz = Y'(ik xi_z + nu xi_r / R), sigma_phiphi = Y'(xi_r / R + nu ik xi_z),
//             Y' = Y / (1 - nu^2): f_n -= sigma_phiphi / R, f_z += ik sigma_zz,
//   bending:  K_nn -= (kappa / R^4)(x^4 - x^2/2 + 3/2).
// The kinematic condition sigma xi = u(R) = G K xi makes sigma an eigenvalue of G K; the one
// with the largest real part is returned (a fluid interface has one non-zero eigenvalue, the
// growth or decay rate, besides its neutral tangential mode; an elastic one two, possibly a
// complex pair: an oscillating mode).

#include <complex>

namespace cortexflow::analysis {

struct InterfaceParameters {
  double radius = 1.0;
  double viscosity_inner = 1.0; ///< dynamic viscosity inside the thread, lambda mu
  double viscosity_outer = 1.0; ///< dynamic viscosity outside, mu
  double tension_axial = 1.0;   ///< tau_z
  double tension_azimuthal = 1.0;
  double shear_modulus = 0.0; ///< G_s of the small-strain Skalak law (0: a fluid interface)
  double area_dilation = 1.0; ///< Skalak's C: K_s = G_s (1 + 2C), nu = C / (1 + C)
  double bending_modulus = 0.0;
  bool tangential_stress = true;
};

/// ParameterError naming the parameter and the allowed range. Tensions of opposite sign (a
/// negative ratio tau_z / tau_phi: one direction compressed) are refused unless the interface
/// has bending rigidity: without it a compressed direction makes arbitrarily short waves grow
/// without bound, so the problem has no finite answer; with it, physics-reference.md 5.2's
/// restricted regime (tau_z < 0) is a well-posed case.
void validate(const InterfaceParameters& p);

/// Growth rate sigma (1/time, real part) and angular frequency (imaginary part) of the mode of
/// wavenumber k > 0 (kR at most 500).
std::complex<double> growth_rate(double wavenumber, const InterfaceParameters& p);

/// Inviscid (Rayleigh) limit, normal-only: sigma^2 = (tau_phi / (rho R^3)) x I1(x)/I0(x)
/// (1 - (tau_z / tau_phi) x^2); returns sigma (0 where sigma^2 < 0).
double inviscid_growth_rate(double wavenumber, double radius, double density, double tension_axial,
                            double tension_azimuthal);

} // namespace cortexflow::analysis
