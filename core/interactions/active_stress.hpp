#pragma once
// ActiveStress: the force of an active surface stress in the cell cortex (Bächer & Gekle, Phys.
// Rev. E 99, 062418 (2019)), from the thin-shell force balance on the geometry of the parabolic
// fit (thinshell/parabolic_fit.hpp; physics-reference.md sections 1.2 and 1.3):
//
//   tau = zeta_2 P + (zeta_1 - zeta_2) p (x) p      (P = I - n n the tangential projector),
//   f   = div_s tau = grad_s zeta_2 + P div_s[(zeta_1 - zeta_2) p (x) p]
//                     - (zeta_1 c_pp + zeta_2 c_qq) n,
//
// with p the unit tangent of the first (axial) direction, q = n x p the second (azimuthal),
// c_pp = p.c.p the normal curvature along p (convex positive) and f the force per area on the
// fluid. Isotropic tension zeta_1 = zeta_2 = zeta gives f = grad_s zeta - 2 H zeta n: a
// positive (contractile) tension pulls a convex membrane inwards, like a surface tension. The
// tangential divergence of the anisotropic part comes from fitting the Cartesian components of
// (zeta_1 - zeta_2) p (x) p over the stencil (sign-free in p, so a director field may flip), its
// normal part from the fitted curvature tensor. The node force is F_i = f_i A_i with the mixed
// Voronoi area A_i.
//
// p comes from an axis a (p = P a / |P a|, the tube axis) or from a per-node director field,
// projected onto the current tangent plane at each force computation. Where the axis is normal
// to the surface (the tips of a capped tube) p is undefined: the node then uses the average of
// p (x) p over the tangent directions, P / 2 (tension (zeta_1 + zeta_2) / 2, isotropic).
//
// Tensions are constants, per-node arrays or profiles (callables of the node positions,
// evaluated once on each cell's reference shape, so that the pattern moves with the material,
// or with profile_on = "current" on the current positions at every force computation).
// The parameters are shared by the interaction handed to cell.add and every cell's copy:
// set_tension between runs changes them for all cells that use it.
//
// Its "energy" is sum_i A_i (zeta_1 + zeta_2) / 2, the surface energy zeta A of a constant
// isotropic tension (whose forces are then -d(zeta A)/dx to discretization order, tested); an
// active stress in general does no work that an energy could describe.

#include "interactions/interaction.hpp"
#include "thinshell/parabolic_fit.hpp"
#include "thinshell/surface_divergence.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cortexflow::interactions {

/// A tension: a constant, one value per node, or a profile of the node positions.
struct TensionSpec {
  enum class Kind { constant, per_node, profile };
  Kind kind = Kind::constant;
  double value = 0.0;
  std::vector<double> values;
  std::function<std::vector<double>(const NodeArrays&)> profile;
  std::string description; ///< for messages and describe()
};

class ActiveStress : public Interaction {
public:
  /// Isotropic: `axial` and `azimuthal` the same spec. Anisotropic: the first direction from
  /// `axis` (non-zero) or from `director` (one non-zero vector per node). ParameterError for a
  /// non-finite constant or array entry, a zero axis or director, a bad stencil name or a
  /// fit order other than 2 (quadric) and 4 (quartic on the two-ring).
  ActiveStress(TensionSpec axial, TensionSpec azimuthal, bool anisotropic,
               std::optional<thinshell::Vec3> axis, std::vector<thinshell::Vec3> director,
               const std::string& stencil, int fit_order,
               const std::string& profile_on = "reference");

  /// Frees this cell's entry in the shared state (a cell replaced by its remeshed successor or
  /// its fragments, or removed).
  ~ActiveStress() override;
  ActiveStress(const ActiveStress&) = delete;
  ActiveStress& operator=(const ActiveStress&) = delete;
  ActiveStress(ActiveStress&&) = delete;
  ActiveStress& operator=(ActiveStress&&) = delete;

  [[nodiscard]] std::string name() const override { return "active_stress"; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override;
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override;
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override;
  [[nodiscard]] std::string describe() const override;
  /// Shares the parameters; per-node tensions and directors follow the material (the
  /// fragment's nodes take those of the parent nodes they continue).
  [[nodiscard]] std::unique_ptr<Interaction>
  for_fragment(const membrane::Mesh& mesh, const NodeArrays& reference, const NodeArrays& positions,
               const FragmentOrigin& origin) const override;

  /// Profiles are evaluated again on the new reference (they follow the material); per-node
  /// tensions and directors stay with the node index.
  void rebase(const membrane::Mesh& mesh, const NodeArrays& reference) override;

  /// Replaces the tensions (same validation as construction) for every cell using this
  /// interaction; profiles are evaluated on each cell's reference shape.
  void set_tension(TensionSpec axial, TensionSpec azimuthal);
  [[nodiscard]] bool anisotropic() const;

private:
  struct State;
  ActiveStress(std::shared_ptr<State> state, int target);
  std::shared_ptr<State> state_;
  int target_ = -1; ///< this cell's entry in the shared state (-1: the unprepared prototype)
  thinshell::FitStencils stencils_;
  mutable thinshell::SurfaceGeometry geometry_;
  mutable std::vector<double> scratch_difference_;
  mutable std::vector<double> scratch_axial_, scratch_azimuthal_;
  mutable thinshell::TensorField scratch_tensor_;
  mutable std::vector<thinshell::SymmetricTensor> scratch_q_;
};

} // namespace cortexflow::interactions
