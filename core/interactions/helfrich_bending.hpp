#pragma once
// HelfrichBending(bending_modulus, spontaneous_curvature, method): discrete Helfrich bending,
// W = 2 kappa_B (H - H0)^2 per area (physics-reference.md section 2.1), with a choice of
// discretisation (section 2.3; Guckenberger et al., CPC 207, 1 (2016)):
//  - "dihedral": the dihedral-spring energy of ESPResSo's IBM_Tribend (Kantor-Nelson /
//    Gompper-Kroll type), E = k_d sum_edges (1 - cos(theta - theta0)) + 2 pi kappa_B chi.
//    On an equilateral triangulation (edge l, centroid distance l/sqrt(3), edges in three
//    directions) bent with principal curvatures c1, c2 the dihedral sum has the density
//    k_d (c1^2 + c2^2) / (2 sqrt(3)) per area (derived in doc/membranes.md), which is the
//    Helfrich density 2 kappa_B H^2 = (kappa_B / 2)(c1^2 + c2^2) + kappa_B K without its
//    Gaussian term for k_d = sqrt(3) kappa_B. The Gaussian term integrates to the constant
//    2 pi kappa_B chi (Gauss-Bonnet, chi = V - E + F), added so that the energy is Helfrich's
//    (8 pi kappa_B for a sphere); it exerts no force. theta0 = H0 d_e, d_e the distance of the
//    two triangles' centroids in the reference shape (the angle between the triangles of a
//    sphere of radius 1/H0, to first order);
//  - "juelicher": Juelicher's discrete mean curvature (J. Phys. I France 6, 1797 (1996)):
//    M_i = (1/4) sum_{edges at i} l_e theta_e, A_i = one third of the area of the triangles at i,
//    E = 2 kappa_B sum_i A_i (M_i / A_i - H0)^2.
//  - "meyer": a force-based scheme (Meyer, Desbrun, Schroeder & Barr 2003, discrete operators):
//    per vertex the mixed Voronoi area A_i, the mean curvature H_i = -(Delta x_i . n_i)/2 from
//    the cotangent Laplace-Beltrami operator, the Gaussian curvature from the angle deficit and
//    Delta_s H with the same operator; the normal force density of physics-reference.md 2.1,
//    f_n = 2 kappa_B [Delta_s H + 2 (H - H0)(H^2 + H H0 - K)], times A_i along n_i. Its
//    "energy" is the diagnostic 2 kappa_B sum_i A_i (H_i - H0)^2; the forces are not its
//    gradient and are tested against analytic force densities instead.
//  - "parabolic": the same force density with H, K and Delta_s H from the thin-shell geometry
//    of the local parabolic fit (thinshell/parabolic_fit.hpp; Bächer & Gekle 2019), so that
//    bending and active stress share one geometry; force-based like "meyer".
// The first two are energies with exact gradients (the forces are -dE/dx, tested by central
// differences).

#include "interactions/interaction.hpp"

namespace cortexflow::interactions {

enum class BendingMethod { dihedral, juelicher, meyer, parabolic };

/// ParameterError for bending_modulus <= 0, a non-finite spontaneous curvature or an unknown
/// method (the message lists the methods).
std::unique_ptr<Interaction> make_helfrich_bending(double bending_modulus,
                                                   double spontaneous_curvature,
                                                   const std::string& method);

} // namespace cortexflow::interactions
