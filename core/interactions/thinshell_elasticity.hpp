#pragma once
// Skalak / neo-Hookean elasticity by the thin-shell route on the parabolic-fit geometry
// (Skalak(..., method="thinshell"); physics-reference.md section 2.1), so that elastic and
// active forces come from one geometry (Bächer & Gekle 2019).
//
// Per node i: the reference shape is fitted once (thinshell/parabolic_fit.hpp), giving an
// orthonormal reference frame (T1, T2) and the fit operator of nodal fields in its coordinates
// (X, Y). Each step the current positions are fitted as such a field: A = [dx/dX, dx/dY] is the
// surface deformation gradient (3 x 2) at the node, C = A^T A the right Cauchy-Green tensor,
// I1 = tr C - 2, I2 = det C - 1, J = sqrt(det C). The Cauchy (current-area) tension is
//   tau = (2 / J) W_1 A A^T + 2 J W_2 P,
// the Cartesian form of tau^ab = (2/J) W_1 G^ab + 2 J W_2 g^ab (principal values
// tau_1 = (2 lambda_1 / lambda_2) W_1 + 2 lambda_1 lambda_2 W_2), with the law's W(I1, I2)
// (strain_energy.hpp) and P = I - n n of the current fit. The force on the fluid is its surface
// divergence, f = div_s tau (thinshell/surface_divergence.hpp), times the current node area.
// The energy is sum_i A0_i W(I1, I2) over the reference node areas; the forces are not its exact
// gradient (force-based, like the active stress) and are tested against the continuum and the
// triangle elements instead.

#include "interactions/interaction.hpp"

namespace cortexflow::interactions {

/// ParameterError unless shear_modulus > 0 (and area_dilation >= 0 for Skalak).
std::unique_ptr<Interaction> make_thinshell_skalak(double shear_modulus, double area_dilation);
std::unique_ptr<Interaction> make_thinshell_neo_hookean(double shear_modulus);

} // namespace cortexflow::interactions
