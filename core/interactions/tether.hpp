#pragma once
// Tether(nodes, stiffness, anchors): harmonic springs that hold the listed nodes of a cell at
// fixed anchor points, the attachment of a proplatelet's base to its megakaryocyte
// (doc/platelet_biogenesis.md):
//   E = (k / 2) sum_i |x_i - a_i|^2,   F_i = -k (x_i - a_i),
// k in force per length per node. The anchors default to the nodes' positions when the
// tether is added to a cell. On a fragment (mesh surgery) the tether keeps the nodes the
// fragment holds, with their anchors, and is dropped from a fragment that holds none.

#include "interactions/interaction.hpp"

#include <vector>

namespace cortexflow::interactions {

class Tether : public Interaction {
public:
  /// ParameterError for no nodes, a negative or repeated node, a stiffness that is not finite
  /// and > 0, or anchors that are neither empty nor one finite point per node.
  Tether(std::vector<int> nodes, double stiffness, std::vector<membrane::Vertex> anchors = {});
  [[nodiscard]] std::string name() const override { return "tether"; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<Tether>(nodes_, stiffness_, anchors_);
  }
  void attach(const NodeArrays& positions) override;
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override;
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Interaction>
  for_fragment(const membrane::Mesh& mesh, const NodeArrays& reference, const NodeArrays& positions,
               const FragmentOrigin& origin) const override;
  /// The tethered nodes hold their material at its anchors: they do not slide.
  void mark_pinned_nodes(std::vector<char>& pinned) const override;

  [[nodiscard]] const std::vector<int>& nodes() const { return nodes_; }
  [[nodiscard]] const std::vector<membrane::Vertex>& anchors() const { return anchors_; }
  [[nodiscard]] double stiffness() const { return stiffness_; }

private:
  std::vector<int> nodes_;
  double stiffness_;
  std::vector<membrane::Vertex> anchors_;
};

} // namespace cortexflow::interactions
