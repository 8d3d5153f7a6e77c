#pragma once
// In-plane elasticity of a membrane by linear finite elements on its triangles (the continuum
// energy of physics-reference.md section 2.1 integrated exactly over each flat triangle). With
// the edge vectors E = [x1 - x0, x2 - x0] of a triangle, its metric G = E^T E and the reference
// metric G0, the invariants of the right Cauchy-Green tensor are
//   I1 = tr(G0^-1 G) - 2,   I2 = det G / det G0 - 1,
// the energy is A0 W(I1, I2), and its exact gradient
//   dE/dE = 2 A0 E (W_1 G0^-1 + W_2 (I2 + 1) G^-1),
// whose columns are minus the forces on nodes 1 and 2 (node 0 takes minus their sum: no net
// force). No local 2D frame is needed, and the forces conserve momentum and angular momentum.

#include "interactions/interaction.hpp"
#include "interactions/strain_energy.hpp"
#include "membrane/triangle_edges.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace cortexflow::interactions {

using membrane::TriangleEdges;

/// What one triangle keeps from its reference shape: the inverse reference metric G0^-1,
/// det G0 and the reference area A0.
struct TriangleReference {
  double m11, m12, m22, det0, area0;
};

/// ParameterError-free: det G0 <= 0 gives det0 <= 0, which the caller checks.
inline TriangleReference triangle_reference(const TriangleEdges& e) {
  const double g11 = e.ax * e.ax + e.ay * e.ay + e.az * e.az;
  const double g12 = e.ax * e.bx + e.ay * e.by + e.az * e.bz;
  const double g22 = e.bx * e.bx + e.by * e.by + e.bz * e.bz;
  const double det = g11 * g22 - g12 * g12;
  return {g22 / det, -g12 / det, g11 / det, det, 0.5 * std::sqrt(std::max(det, 0.0))};
}

/// Energy A0 W of one triangle; with `gradient` also dE/da and dE/db (the forces on nodes 1
/// and 2 are their negatives, node 0 gets their sum).
template <class Law>
inline double triangle_energy(const Law& law, const TriangleReference& r, const TriangleEdges& e,
                              std::array<double, 3>* gradient_a = nullptr,
                              std::array<double, 3>* gradient_b = nullptr) {
  const double g11 = e.ax * e.ax + e.ay * e.ay + e.az * e.az;
  const double g12 = e.ax * e.bx + e.ay * e.by + e.az * e.bz;
  const double g22 = e.bx * e.bx + e.by * e.by + e.bz * e.bz;
  const double det = g11 * g22 - g12 * g12;
  const double i1 = r.m11 * g11 + 2.0 * r.m12 * g12 + r.m22 * g22 - 2.0;
  const double j2 = det / r.det0; // (lambda1 lambda2)^2 = I2 + 1
  const auto w = law(i1, j2 - 1.0);
  if (gradient_a != nullptr) {
    // K = W_1 G0^-1 + W_2 (I2 + 1) G^-1; the gradient columns are 2 A0 E K.
    const double s = w.w2 * j2 / det;
    const double k11 = w.w1 * r.m11 + s * g22;
    const double k12 = w.w1 * r.m12 - s * g12;
    const double k22 = w.w1 * r.m22 + s * g11;
    const double c = 2.0 * r.area0;
    *gradient_a = {c * (k11 * e.ax + k12 * e.bx), c * (k11 * e.ay + k12 * e.by),
                   c * (k11 * e.az + k12 * e.bz)};
    *gradient_b = {c * (k12 * e.ax + k22 * e.bx), c * (k12 * e.ay + k22 * e.by),
                   c * (k12 * e.az + k22 * e.bz)};
  }
  return r.area0 * w.w;
}

template <class Law> class TriangleElasticity : public Interaction {
public:
  TriangleElasticity(std::string name, Law law) : name_(std::move(name)), law_(law) {}

  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<TriangleElasticity>(name_, law_);
  }
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override;
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override;
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override;
  [[nodiscard]] std::string describe() const override;
  /// tau = (2/J) W_1 E G0^-1 E^T + 2 J W_2 (I - n n) per triangle (physics-reference.md 2.1:
  /// tau^ab = (2/J) W_1 G^ab + 2 J W_2 g^ab pushed forward to Cartesian components).
  bool add_triangle_tensions(const membrane::Mesh& mesh, const NodeArrays& positions,
                             std::vector<std::array<double, 6>>& tension) const override;

private:
  template <bool with_forces>
  double run(const membrane::Mesh& mesh, const NodeArrays& positions, NodeArrays* forces) const;

  std::string name_;
  Law law_;
  std::vector<TriangleReference> reference_; ///< per triangle
};

} // namespace cortexflow::interactions
