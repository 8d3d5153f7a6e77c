#pragma once
// AreaConservation(global_modulus, local_modulus): penalties on the total membrane area A and on
// each triangle's area A_t,
//   E = (k_global / 2)(A - A0)^2 / A0 + sum_t (k_local / 2)(A_t - A0_t)^2 / A0_t,
// with the reference areas from the stress-free shape; dA_t/dx_k = (1/2) n_t x (x_{k+2} -
// x_{k+1}) for the corner k of triangle t (counter-clockwise), n_t its unit normal.

#include "interactions/interaction.hpp"

namespace cortexflow::interactions {

class AreaConservation : public Interaction {
public:
  /// ParameterError unless both moduli are finite, >= 0, and one of them > 0.
  AreaConservation(double global_modulus, double local_modulus);
  [[nodiscard]] std::string name() const override { return "area_conservation"; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<AreaConservation>(global_, local_);
  }
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override;
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override;
  [[nodiscard]] std::string describe() const override;
  /// A fragment's total-area target is its area at the cut times A0 / A of the parent then
  /// (as VolumeConservation::for_fragment); the triangles' targets come from its reference.
  [[nodiscard]] std::unique_ptr<Interaction>
  for_fragment(const membrane::Mesh& mesh, const NodeArrays& reference, const NodeArrays& positions,
               const FragmentOrigin& origin) const override;
  /// The triangles' targets come from the new reference; the total-area target stays.
  void rebase(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  /// The triangles' targets from the scaled reference, the total-area target by factor^2.
  void rescale(const membrane::Mesh& mesh, const NodeArrays& reference, double factor) override {
    rebase(mesh, reference);
    area0_ *= factor * factor;
  }

private:
  template <bool with_forces>
  double run(const membrane::Mesh& mesh, const NodeArrays& positions, NodeArrays* forces) const;

  double global_;
  double local_;
  double area0_ = 0.0;
  std::vector<double> triangle_area0_;
};

} // namespace cortexflow::interactions
