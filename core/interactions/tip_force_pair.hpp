#pragma once
// TipForcePair(tip_nodes, base_nodes, force): two opposite forces of magnitude F that push a
// tube's tip away from its base along the line between them, the elongation of a
// proplatelet by microtubule sliding in its shaft (doc/platelet_biogenesis.md). With c_tip and
// c_base the mean positions of the two node sets and L = |c_tip - c_base|,
//   E = -F L,   F_i = -dE/dx_i = +F u / n_tip (tip nodes), -F u / n_base (base nodes),
// u = (c_tip - c_base) / L: a force pair that follows the tube as it bends, with no net force
// and no net torque. F > 0 extends, F < 0 compresses. A fragment keeps the pair only if it
// holds nodes of both sets (a released platelet carries no microtubule motor).

#include "interactions/interaction.hpp"

#include <vector>

namespace cortexflow::interactions {

class TipForcePair : public Interaction {
public:
  /// ParameterError for an empty or repeated node set, sets that share a node, or a force
  /// that is not finite.
  TipForcePair(std::vector<int> tip_nodes, std::vector<int> base_nodes, double force);
  [[nodiscard]] std::string name() const override { return "tip_force_pair"; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<TipForcePair>(tip_, base_, force_);
  }
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override;
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Interaction>
  for_fragment(const membrane::Mesh& mesh, const NodeArrays& reference, const NodeArrays& positions,
               const FragmentOrigin& origin) const override;
  /// The tip and base nodes carry the forces: they do not slide.
  void mark_pinned_nodes(std::vector<char>& pinned) const override;

  [[nodiscard]] double force() const { return force_; }

private:
  std::vector<int> tip_, base_;
  double force_;
};

} // namespace cortexflow::interactions
