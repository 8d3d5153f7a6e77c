#pragma once
// Thin-shell geometry of a triangulated membrane by local parabolic fitting (Bächer & Gekle,
// Phys. Rev. E 99, 062418 (2019); the algorithm of physics-reference.md section 1.3).
//
// For every node i: a first normal n0 (the area-weighted normals of its triangles), a frame
// (t1, t2, n) with the node at the origin, the neighbours' local coordinates (xi, eta, h), and
// the least-squares fit h = A xi^2 + B xi eta + C eta^2 + D xi + E eta of the graph through the
// node. The normal is then turned to the fitted one, n ~ (-D, -E, 1), and the fit repeated until
// the slopes D, E vanish (|D|, |E| < 1e-9): in that frame the metric is the identity at the node
// and the Christoffel symbols Gamma^g_ab = h_g h_ab / W vanish there, so covariant derivatives at
// the node are plain derivatives in (xi, eta). From the fit:
//   curvature tensor c_ab = -h_ab / sqrt(W) (convex positive, W = 1 + D^2 + E^2),
//   H = (1/2) g^ab c_ab, K = det c / det g, principal curvatures and directions of c.
// The same least-squares operator fits any nodal field phi (phi_j - phi_i over the stencil):
// its surface gradient is (phi_xi, phi_eta) and its Laplace-Beltrami operator phi_xixi +
// phi_etaeta at the node.
//
// A quartic fit (adding the cubic and quartic monomials, 14 unknowns, on the two-ring) removes
// the quadric's truncation error in H (O(h^2) on irregular meshes, whose node-to-node scatter a
// second derivative of H amplifies to O(1)): bending by fit, which needs Delta_s H, uses it.
//
// Stencils: the one-ring, or the two-ring (every node at most two edges away) where the one-ring
// has fewer than 5 neighbours (the fit has 5 unknowns) or its fit is ill-conditioned. A fit whose
// condition number (of the normal equations, coordinates scaled by the mean neighbour distance)
// exceeds `max_condition` even on the two-ring is never used: SimulationError naming the node.

#include "membrane/mesh.hpp"
#include "membrane/node_arrays.hpp"

#include <array>
#include <string>
#include <vector>

namespace cortexflow::thinshell {

using Vec3 = std::array<double, 3>;

enum class Stencil {
  automatic, ///< one-ring, two-ring where the one-ring is too small or ill-conditioned
  one_ring,  ///< one-ring only; a node with fewer than 5 neighbours is an error
  two_ring   ///< two-ring everywhere (more points, smoother, about 3 times the cost)
};

/// "auto", "one_ring" or "two_ring"; ParameterError naming `owner` otherwise.
Stencil parse_stencil(const std::string& owner, const std::string& name);

/// The neighbour lists of every node for a mesh and a stencil choice (topology only, built once).
class FitStencils {
public:
  FitStencils() = default;
  /// `order` 2: the quadric (5 unknowns); 4: the quartic (14 unknowns, always on the two-ring).
  /// ParameterError (naming the node) if a node has fewer neighbours than unknowns in the
  /// stencils it may use, or for another order.
  FitStencils(const membrane::Mesh& mesh, Stencil stencil, int order, const std::string& owner);

  [[nodiscard]] Stencil stencil() const { return stencil_; }
  [[nodiscard]] int order() const { return order_; }
  [[nodiscard]] const std::vector<int>& one_ring_offsets() const { return one_offsets_; }
  [[nodiscard]] const std::vector<int>& one_ring_nodes() const { return one_nodes_; }
  [[nodiscard]] const std::vector<int>& two_ring_offsets() const { return two_offsets_; }
  [[nodiscard]] const std::vector<int>& two_ring_nodes() const { return two_nodes_; }

private:
  Stencil stencil_ = Stencil::automatic;
  int order_ = 2;
  std::vector<int> one_offsets_, one_nodes_, two_offsets_, two_nodes_;
};

/// Per-node geometry of the last fit (structure of arrays, one entry per node).
struct SurfaceGeometry {
  std::vector<Vec3> normal;   ///< outward unit normal of the converged fit
  std::vector<Vec3> tangent1; ///< orthonormal tangent frame (t1, t2, normal)
  std::vector<Vec3> tangent2;
  std::vector<double> c11, c12, c22; ///< curvature tensor in (t1, t2), convex positive
  std::vector<double> mean_curvature;
  std::vector<double> gaussian_curvature;
  std::vector<double> area;      ///< mixed Voronoi area (sums to the surface area)
  std::vector<double> condition; ///< condition number of the fit's normal equations
  std::vector<int> iterations;   ///< normal re-orientations until the slopes vanished
  /// The fit operator: node i's stencil is nodes[offsets[i] .. offsets[i+1]); the coefficient
  /// X in {A, B, C, D, E} of a field phi is sum_j weight_X[j] (phi_j - phi_i) over it.
  std::vector<int> offsets, nodes;
  std::vector<double> weight_a, weight_b, weight_c, weight_d, weight_e;

  [[nodiscard]] std::size_t size() const { return normal.size(); }
  /// Surface gradient (xi and eta components in the frame of node i) of a nodal field.
  [[nodiscard]] std::array<double, 2> gradient(std::size_t i,
                                               const std::vector<double>& field) const;
  /// Laplace-Beltrami operator of a nodal field at node i.
  [[nodiscard]] double laplacian(std::size_t i, const std::vector<double>& field) const;
};

struct FitOptions {
  int max_iterations = 50;
  double slope_tolerance = 1e-9;
  /// After max_iterations a fit whose slopes are below this is still used (the normal is then
  /// settled to this tilt); otherwise SimulationError. A tilt of 1e-3 rad changes the fitted
  /// curvature and forces by relative O(1e-3), still an order below the fit's own O(h^2)
  /// error (1e-2 on the meshes in use); on strongly sheared stencils (the tip of a retracting
  /// proplatelet, the base of one in fast flow) the secant iteration creeps at 1e-6..2e-4
  /// without converging further (measured: 1.2e-4 and 1.3e-4 stopped the proplatelet in
  /// uniform flow at 14 mm/s and in shear at 7 mm/s with 1e-4).
  double settled_tolerance = 1e-3;
  /// Beyond this the one-ring fit falls back to the two-ring, and the two-ring fit is an error.
  double max_condition = 1e8;
};

/// Fits every node of `positions` (one entry per mesh vertex; minimum images along the mesh's
/// periodic axes). SimulationError naming the node for an ill-conditioned fit or one whose
/// normal does not settle.
void fit_geometry(const membrane::Mesh& mesh, const membrane::NodeArrays& positions,
                  const FitStencils& stencils, const FitOptions& options, SurfaceGeometry& out);

} // namespace cortexflow::thinshell
