#pragma once
// Tangential redistribution of a membrane's nodes: the mesh follows the shape of the surface,
// not its material (an arbitrary Lagrangian-Eulerian motion of the nodes over the surface).
//
// Nodes advected with the fluid are material points. Where the material flows a long way over
// the surface (a contracting cortex with little shear elasticity, a proplatelet retracting
// towards its tether) their triangles squash and shear until the local fits fail, although the
// surface itself stays smooth (doc/platelet_biogenesis.md). Here each node moves within the
// surface towards the centre of its one-ring, and the material it then sits on gets its
// reference position:
//   1. Target: the umbrella (centroid of the one-ring neighbours), its component in the node's
//      tangent plane (normal: area-weighted over the one-ring), times `strength`.
//   2. Shape: the moved node is put on the quadric h(u, v) = a u^2 + b uv + c v^2 + d u + e v
//      fitted by least squares to the two-ring in the node's tangent frame (the height the
//      node itself has is 0), so the surface changes at third order in the move.
//   3. Reference: the moved node's barycentric coordinates in the one-ring triangle it moved
//      into (of its projection onto that triangle's plane); its new reference position is the
//      same combination of the reference positions of that triangle's corners. The in-plane
//      deformation map from the reference to the current shape is thereby interpolated
//      linearly onto the new nodes, so elastic energies and tensions stay those of the same
//      material state (to the interpolation's second order in the edge length).
// With the nodes' displacements since the last redistribution, step 1 also takes each node
// back by the tangential part of its displacement less the cell's rigid motion (none for a cell
// with pinned nodes, which hold it): the mesh then
// moves with the surface's shape (its rigid motion and normal velocity), and the material flows
// through it (a sink of material at a retracting tip, a cortex flowing towards a furrow, a
// tank-treading membrane), which the smoothing alone cannot keep up with.
// All nodes move at once from the previous positions (a Jacobi sweep); a triangle that would
// turn over keeps its corners where they were. Nodes marked as pinned (tethers, tip forces,
// external forces act on their material) do not move.
//
// Per-node data of the interactions (tension arrays, directors) stay with the node index: on
// nodes that slide, they follow the mesh, not the material (interactions' rebase()).

#include "membrane/mesh.hpp"
#include "membrane/node_arrays.hpp"

#include <vector>

namespace cortexflow::membrane {

/// The shape quality of every triangle at `positions`: 4 sqrt(3) A / (l1^2 + l2^2 + l3^2), 1 for
/// an equilateral triangle and 0 for a degenerate one.
[[nodiscard]] std::vector<double> triangle_qualities(const Mesh& mesh, const NodeArrays& positions);

struct RedistributionOptions {
  /// Fraction of the tangential umbrella displacement taken per pass, 0 < strength <= 1.
  double strength = 0.5;
  /// Sweeps per call, >= 1.
  int passes = 1;
  /// Whether a cell's redistribution undoes the tangential non-rigid drift of its nodes since
  /// the last one (Cell::redistribute_nodes; the module comment).
  /// Experimental, off by default: on the retracting proplatelet it fails sooner than the
  /// smoothing alone (doc/membranes.md).
  bool undo_drift = false;
};

/// Throws ParameterError naming the option and its allowed range.
void validate(const RedistributionOptions& options);

struct RedistributionResult {
  NodeArrays positions;
  NodeArrays reference;
  /// The largest distance a node moved (summed over the passes).
  double largest_move = 0.0;
  /// The worst triangle quality before and after.
  double worst_quality_before = 0.0;
  double worst_quality_after = 0.0;
  /// Node moves undone because a triangle would have turned over (all passes).
  int kept_nodes = 0;
};

/// Redistributes the nodes of a cell with `positions` and stress-free `reference` (module
/// comment); `pinned[i] != 0`: node i stays (empty: none pinned). `drift` (optional): each
/// node's displacement since the last redistribution; the tangential part of its non-rigid
/// part is undone in the first pass, so that the mesh follows the rigid motion and the normal
/// motion of the surface but not the material's flow over it.
[[nodiscard]] RedistributionResult
redistribute_tangentially(const Mesh& mesh, const NodeArrays& positions,
                          const NodeArrays& reference, const std::vector<char>& pinned,
                          const RedistributionOptions& options, const NodeArrays* drift = nullptr);

} // namespace cortexflow::membrane
