#pragma once
// The surface divergence of a tangential tensor field on the fitted geometry
// (physics-reference.md section 1.2): for T = tau^ab a_a (x) a_b,
//   div_s T = (nabla_a tau^ab) a_b - (tau^ab c_ab) n,
// the force per area that a membrane stress exerts on the fluid. The tangential part comes from
// fitting the six Cartesian components of T over each node's stencil (sum_a t_a . d_a T,
// projected onto the tangent plane), the normal part from the fitted curvature tensor. Shared
// by the active stress and the thin-shell elasticity.

#include "thinshell/parabolic_fit.hpp"

#include <array>
#include <vector>

namespace cortexflow::thinshell {

/// A symmetric 3x3 Cartesian tensor: xx, yy, zz, xy, xz, yz.
using SymmetricTensor = std::array<double, 6>;

/// A nodal field of symmetric tensors, one nodal field per component.
struct TensorField {
  std::array<std::vector<double>, 6> components;
  void resize(std::size_t n) {
    for (auto& c : components) {
      c.resize(n);
    }
  }
  void set(std::size_t i, const SymmetricTensor& t) {
    for (std::size_t c = 0; c < 6; ++c) {
      components[c][i] = t[c];
    }
  }
};

/// u . T . v.
inline double bilinear(const SymmetricTensor& t, const Vec3& u, const Vec3& v) {
  return u[0] * (t[0] * v[0] + t[3] * v[1] + t[4] * v[2]) +
         u[1] * (t[3] * v[0] + t[1] * v[1] + t[5] * v[2]) +
         u[2] * (t[4] * v[0] + t[5] * v[1] + t[2] * v[2]);
}

/// T : c at node i (T's components in the node's frame against the fitted curvature tensor).
inline double contract_with_curvature(const SurfaceGeometry& g, std::size_t i,
                                      const SymmetricTensor& t) {
  const Vec3& t1 = g.tangent1[i];
  const Vec3& t2 = g.tangent2[i];
  return bilinear(t, t1, t1) * g.c11[i] + 2.0 * bilinear(t, t1, t2) * g.c12[i] +
         bilinear(t, t2, t2) * g.c22[i];
}

/// The tangential part of div_s T at node i: P (sum_a t_a . d_a T).
inline Vec3 tangential_divergence(const SurfaceGeometry& g, std::size_t i, const TensorField& t) {
  std::array<std::array<double, 2>, 6> d{};
  for (std::size_t c = 0; c < 6; ++c) {
    d[c] = g.gradient(i, t.components[c]);
  }
  static constexpr std::array<std::array<std::size_t, 3>, 3> index = {
      {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}}};
  const Vec3& t1 = g.tangent1[i];
  const Vec3& t2 = g.tangent2[i];
  Vec3 divergence{};
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t m = 0; m < 3; ++m) {
      divergence[k] += t1[m] * d[index[m][k]][0] + t2[m] * d[index[m][k]][1];
    }
  }
  const Vec3& n = g.normal[i];
  const double along_normal = divergence[0] * n[0] + divergence[1] * n[1] + divergence[2] * n[2];
  for (std::size_t k = 0; k < 3; ++k) {
    divergence[k] -= along_normal * n[k];
  }
  return divergence;
}

} // namespace cortexflow::thinshell
