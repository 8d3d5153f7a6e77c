#include "membrane/mesh_redistribution.hpp"

#include "membrane/triangle_edges.hpp"
#include "utils/errors.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace cortexflow::membrane {

namespace {

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec add_scaled(const Vec& a, const Vec& b, double s) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec normalized(const Vec& a) {
  const double length = std::sqrt(dot(a, a));
  return {a[0] / length, a[1] / length, a[2] / length};
}

/// p_j - p_i, as a minimum image along the mesh's periodic axes.
Vec relative(const Mesh& mesh, const NodeArrays& p, int i, int j) {
  const auto& period = mesh.period();
  const auto a = static_cast<std::size_t>(i);
  const auto b = static_cast<std::size_t>(j);
  return {minimum_image(p.x[b] - p.x[a], period[0]), minimum_image(p.y[b] - p.y[a], period[1]),
          minimum_image(p.z[b] - p.z[a], period[2])};
}

Vec triangle_normal(const Mesh& mesh, const NodeArrays& p, const Triangle& t) {
  const auto e = triangle_edges(mesh, p, t);
  return cross({e.ax, e.ay, e.az}, {e.bx, e.by, e.bz});
}

/// The local quadric h(u, v) of a node's neighbourhood in its tangent frame.
struct Quadric {
  std::array<double, 5> c{}; ///< a, b, c, d, e of h = a u^2 + b uv + c v^2 + d u + e v
  [[nodiscard]] double height(double u, double v) const {
    return c[0] * u * u + c[1] * u * v + c[2] * v * v + c[3] * u + c[4] * v;
  }
};

/// Least-squares fit of h = sum_k c_k phi_k(u, v) over `points` (u, v, h) with the first N of
/// the basis u^2, uv, v^2, u, v, in units of `scale` (conditioning), by the normal equations
/// (fixed-size: no heap, no dynamic kernels). False if the points do not determine it.
template <int N>
bool fit_basis(const std::vector<Vec>& points, double scale, Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<double, N, N> normal = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> rhs = Eigen::Matrix<double, N, 1>::Zero();
  for (const auto& point : points) {
    const double u = point[0] / scale;
    const double v = point[1] / scale;
    Eigen::Matrix<double, N, 1> phi;
    if constexpr (N == 5) {
      phi << u * u, u * v, v * v, u, v;
    } else {
      phi << u, v;
    }
    normal += phi * phi.transpose();
    rhs += phi * (point[2] / scale);
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, N, N>> lu(normal);
  if (static_cast<int>(points.size()) < N || lu.rank() < N) {
    return false;
  }
  x = lu.solve(rhs);
  return x.allFinite();
}

/// The quadric through the neighbours; with too few points or a degenerate set, the
/// least-squares plane; failing that, h = 0.
Quadric fit_quadric(const std::vector<Vec>& points, double scale) {
  Quadric q;
  Eigen::Matrix<double, 5, 1> full;
  if (fit_basis<5>(points, scale, full)) {
    // Back to lengths: h = scale h'(u / scale, v / scale).
    q.c = {full(0) / scale, full(1) / scale, full(2) / scale, full(3), full(4)};
    return q;
  }
  Eigen::Matrix<double, 2, 1> plane;
  if (fit_basis<2>(points, scale, plane)) {
    q.c[3] = plane(0);
    q.c[4] = plane(1);
  }
  return q;
}

/// The non-rigid part of the nodes' displacements `drift`: minus the least-squares rigid motion
/// (translation and, for a mesh not closed through a periodic axis, a small rotation about the
/// centroid of `p`), which the mesh follows as a whole.
NodeArrays non_rigid_part(const Mesh& mesh, const NodeArrays& p, const NodeArrays& drift) {
  const std::size_t n = p.size();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    translation += Eigen::Vector3d(drift.x[i], drift.y[i], drift.z[i]);
    centre += Eigen::Vector3d(p.x[i], p.y[i], p.z[i]);
  }
  translation /= static_cast<double>(n);
  centre /= static_cast<double>(n);
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  if (!closed_through_period(mesh)) {
    // D_i - T = w x r_i in the least-squares sense: (sum |r|^2 I - r r^T) w = sum r x (D - T).
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d r = Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) - centre;
      const Eigen::Vector3d d = Eigen::Vector3d(drift.x[i], drift.y[i], drift.z[i]) - translation;
      inertia += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
      moment += r.cross(d);
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(inertia);
    if (lu.rank() == 3) {
      rotation = lu.solve(moment);
    }
  }
  NodeArrays rest(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d r = Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) - centre;
    const Eigen::Vector3d d =
        Eigen::Vector3d(drift.x[i], drift.y[i], drift.z[i]) - translation - rotation.cross(r);
    rest.x[i] = d[0];
    rest.y[i] = d[1];
    rest.z[i] = d[2];
  }
  return rest;
}

/// One Jacobi sweep: new positions and references of every node from `p` and `ref`; with
/// `drift` (non-rigid displacements since the last redistribution) each node also goes back by
/// its tangential part.
void sweep(const Mesh& mesh, const NodeArrays& p, const NodeArrays& ref,
           const std::vector<char>& pinned, double strength, const NodeArrays* drift,
           NodeArrays& p_new, NodeArrays& ref_new, int& kept) {
  const auto& offsets = mesh.one_ring_offsets();
  const auto& ring = mesh.one_ring_vertices();
  const int n = mesh.vertex_count();
  p_new = p;
  ref_new = ref;
  std::vector<int> seen(static_cast<std::size_t>(n), -1);
  std::vector<Vec> local;
  // Area-weighted node normals of the shape before the sweep (pinned nodes too): what a
  // triangle's orientation is judged against.
  std::vector<Vec> node_normal(static_cast<std::size_t>(n), Vec{});
  for (const auto& t : mesh.triangles()) {
    const Vec c = triangle_normal(mesh, p, t);
    for (int corner : t) {
      auto& m = node_normal[static_cast<std::size_t>(corner)];
      m = add_scaled(m, c, 1.0);
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (!pinned.empty() && pinned[si] != 0) {
      continue;
    }
    const int begin = offsets[si];
    const int end = offsets[si + 1];
    const int valence = end - begin;
    // The umbrella (centroid of the one-ring).
    const Vec& normal = node_normal[si];
    Vec umbrella{};
    double edge_sum = 0.0;
    for (int k = begin; k < end; ++k) {
      const Vec rj = relative(mesh, p, i, ring[static_cast<std::size_t>(k)]);
      umbrella = add_scaled(umbrella, rj, 1.0 / valence);
      edge_sum += std::sqrt(dot(rj, rj));
    }
    const double normal_length = std::sqrt(dot(normal, normal));
    if (!(normal_length > 0.0) || !std::isfinite(normal_length)) {
      continue;
    }
    const Vec nu = {normal[0] / normal_length, normal[1] / normal_length,
                    normal[2] / normal_length};
    // Tangent frame: e1 along the axis least aligned with the normal, made orthogonal.
    const int axis = std::abs(nu[0]) <= std::abs(nu[1]) && std::abs(nu[0]) <= std::abs(nu[2]) ? 0
                     : std::abs(nu[1]) <= std::abs(nu[2])                                     ? 1
                                                                                              : 2;
    Vec seed{};
    seed[static_cast<std::size_t>(axis)] = 1.0;
    const Vec e1 = normalized(add_scaled(seed, nu, -dot(seed, nu)));
    const Vec e2 = cross(nu, e1);
    // The two-ring in the frame (u, v, h).
    local.clear();
    seen[si] = i;
    for (int k = begin; k < end; ++k) {
      const int j = ring[static_cast<std::size_t>(k)];
      const auto sj = static_cast<std::size_t>(j);
      const Vec rj = relative(mesh, p, i, j);
      if (seen[sj] != i) {
        seen[sj] = i;
        local.push_back({dot(rj, e1), dot(rj, e2), dot(rj, nu)});
      }
      for (int l = offsets[sj]; l < offsets[sj + 1]; ++l) {
        const int m = ring[static_cast<std::size_t>(l)];
        if (seen[static_cast<std::size_t>(m)] != i) {
          seen[static_cast<std::size_t>(m)] = i;
          // Through j, so that a periodic mesh takes the image next to i.
          const Vec r = add_scaled(rj, relative(mesh, p, j, m), 1.0);
          local.push_back({dot(r, e1), dot(r, e2), dot(r, nu)});
        }
      }
    }
    const Quadric quadric = fit_quadric(local, edge_sum / valence);
    double u0 = strength * dot(umbrella, e1);
    double v0 = strength * dot(umbrella, e2);
    if (drift != nullptr) {
      const Vec d{drift->x[si], drift->y[si], drift->z[si]};
      u0 -= dot(d, e1);
      v0 -= dot(d, e2);
    }
    // The one-ring triangle the moved node lies in (its projection on the triangle's plane);
    // a move out of the one-ring is halved until it is inside.
    for (double shrink = 1.0; shrink > 0.1; shrink *= 0.5) {
      const double u = shrink * u0;
      const double v = shrink * v0;
      Vec q = add_scaled(add_scaled({}, e1, u), e2, v);
      q = add_scaled(q, nu, quadric.height(u, v));
      double best = -1.0;
      int best_k = -1;
      double best_b = 0.0;
      double best_c = 0.0;
      for (int k = begin; k < end; ++k) {
        const int j = ring[static_cast<std::size_t>(k)];
        const int next = ring[static_cast<std::size_t>(k + 1 < end ? k + 1 : begin)];
        const Vec rj = relative(mesh, p, i, j);
        const Vec rn = relative(mesh, p, i, next);
        const double g11 = dot(rj, rj);
        const double g12 = dot(rj, rn);
        const double g22 = dot(rn, rn);
        const double det = g11 * g22 - g12 * g12;
        if (!(det > 0.0)) {
          continue;
        }
        const double b = (g22 * dot(rj, q) - g12 * dot(rn, q)) / det;
        const double c = (g11 * dot(rn, q) - g12 * dot(rj, q)) / det;
        const double score = std::min({1.0 - b - c, b, c});
        if (score > best || best_k < 0) {
          best = score;
          best_k = k;
          best_b = b;
          best_c = c;
        }
      }
      if (best_k < 0 || best < -1e-12) {
        continue;
      }
      const int j = ring[static_cast<std::size_t>(best_k)];
      const int next = ring[static_cast<std::size_t>(best_k + 1 < end ? best_k + 1 : begin)];
      p_new.x[si] = p.x[si] + q[0];
      p_new.y[si] = p.y[si] + q[1];
      p_new.z[si] = p.z[si] + q[2];
      const Vec reference_j = relative(mesh, ref, i, j);
      const Vec reference_next = relative(mesh, ref, i, next);
      ref_new.x[si] = ref.x[si] + best_b * reference_j[0] + best_c * reference_next[0];
      ref_new.y[si] = ref.y[si] + best_b * reference_j[1] + best_c * reference_next[1];
      ref_new.z[si] = ref.z[si] + best_b * reference_j[2] + best_c * reference_next[2];
      break;
    }
  }
  // A triangle that would turn over keeps its corners where they were: one upright against
  // its corners' normals that would not be any more, or one whose reference would flip (a
  // triangle already turned over may move, and so untangle). Repeated until none does (at
  // worst every node stays).
  const auto& triangles = mesh.triangles();
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& t : triangles) {
      Vec up{};
      for (int corner : t) {
        up = add_scaled(up, node_normal[static_cast<std::size_t>(corner)], 1.0);
      }
      const bool flipped =
          (dot(triangle_normal(mesh, p, t), up) > 0.0 &&
           dot(triangle_normal(mesh, p_new, t), up) <= 0.0) ||
          dot(triangle_normal(mesh, ref_new, t), triangle_normal(mesh, ref, t)) <= 0.0;
      if (!flipped) {
        continue;
      }
      for (int corner : t) {
        const auto s = static_cast<std::size_t>(corner);
        if (p_new.x[s] != p.x[s] || p_new.y[s] != p.y[s] || p_new.z[s] != p.z[s]) {
          p_new.x[s] = p.x[s];
          p_new.y[s] = p.y[s];
          p_new.z[s] = p.z[s];
          ref_new.x[s] = ref.x[s];
          ref_new.y[s] = ref.y[s];
          ref_new.z[s] = ref.z[s];
          ++kept;
          changed = true;
        }
      }
    }
  }
}

} // namespace

std::vector<double> triangle_qualities(const Mesh& mesh, const NodeArrays& positions) {
  std::vector<double> quality;
  quality.reserve(static_cast<std::size_t>(mesh.triangle_count()));
  for (const auto& t : mesh.triangles()) {
    const auto e = triangle_edges(mesh, positions, t);
    const Vec a{e.ax, e.ay, e.az};
    const Vec b{e.bx, e.by, e.bz};
    const Vec c = sub(b, a);
    const double squares = dot(a, a) + dot(b, b) + dot(c, c);
    const Vec normal = cross(a, b);
    const double area = 0.5 * std::sqrt(dot(normal, normal));
    quality.push_back(squares > 0.0 ? 4.0 * std::sqrt(3.0) * area / squares : 0.0);
  }
  return quality;
}

void validate(const RedistributionOptions& options) {
  if (!(options.strength > 0.0 && options.strength <= 1.0)) {
    throw_parameter_error("MeshRedistribution", "strength", options.strength,
                          "0 < strength <= 1 (the fraction of the tangential umbrella move)");
  }
  if (options.passes < 1 || options.passes > 100) {
    throw_parameter_error("MeshRedistribution", "passes", options.passes,
                          "an integer from 1 to 100");
  }
}

RedistributionResult redistribute_tangentially(const Mesh& mesh, const NodeArrays& positions,
                                               const NodeArrays& reference,
                                               const std::vector<char>& pinned,
                                               const RedistributionOptions& options,
                                               const NodeArrays* drift) {
  validate(options);
  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  if (positions.size() != n || reference.size() != n || (!pinned.empty() && pinned.size() != n)) {
    throw ParameterError("MeshRedistribution: positions, reference and pinned need one entry per "
                         "node of the mesh (" +
                         std::to_string(n) + ")");
  }
  RedistributionResult result;
  const auto before = triangle_qualities(mesh, positions);
  result.worst_quality_before =
      before.empty() ? 0.0 : *std::min_element(before.begin(), before.end());
  result.positions = positions;
  result.reference = reference;
  NodeArrays p_new;
  NodeArrays ref_new;
  NodeArrays non_rigid;
  if (drift != nullptr && drift->size() == n) {
    // A cell with pinned nodes is held by them (a tether): its whole drift is the material's.
    const bool held = std::any_of(pinned.begin(), pinned.end(), [](char c) { return c != 0; });
    non_rigid = held ? *drift : non_rigid_part(mesh, positions, *drift);
  }
  for (int pass = 0; pass < options.passes; ++pass) {
    const NodeArrays* undo = pass == 0 && !non_rigid.empty() ? &non_rigid : nullptr;
    sweep(mesh, result.positions, result.reference, pinned, options.strength, undo, p_new, ref_new,
          result.kept_nodes);
    std::swap(result.positions, p_new);
    std::swap(result.reference, ref_new);
  }
  const auto& period = mesh.period();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec d{minimum_image(result.positions.x[i] - positions.x[i], period[0]),
                minimum_image(result.positions.y[i] - positions.y[i], period[1]),
                minimum_image(result.positions.z[i] - positions.z[i], period[2])};
    result.largest_move = std::max(result.largest_move, std::sqrt(dot(d, d)));
  }
  const auto after = triangle_qualities(mesh, result.positions);
  result.worst_quality_after = after.empty() ? 0.0 : *std::min_element(after.begin(), after.end());
  return result;
}

} // namespace cortexflow::membrane
