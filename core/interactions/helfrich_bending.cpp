#include "interactions/helfrich_bending.hpp"

#include "interactions/dihedral_geometry.hpp"
#include "membrane/node_areas.hpp"
#include "thinshell/parabolic_fit.hpp"
#include "utils/errors.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace cortexflow::interactions {

namespace {

// The helpers below run once per edge or triangle in the bending loops; GCC 12 does not inline
// them on its own (measured: a quarter of the Juelicher time in calls).
[[gnu::always_inline]] inline Vec3 node(const NodeArrays& p, int i) {
  const auto k = static_cast<std::size_t>(i);
  return {p.x[k], p.y[k], p.z[k]};
}

/// Position of vertex i as seen from `origin` (minimum image along periodic axes).
[[gnu::always_inline]] inline Vec3 image_near(const membrane::Mesh& mesh, const NodeArrays& p,
                                              int i, const Vec3& origin) {
  const Vec3 x = node(p, i);
  const auto& period = mesh.period();
  return {origin[0] + membrane::minimum_image(x[0] - origin[0], period[0]),
          origin[1] + membrane::minimum_image(x[1] - origin[1], period[1]),
          origin[2] + membrane::minimum_image(x[2] - origin[2], period[2])};
}

[[gnu::always_inline]] inline DihedralAngle
flap_angle(const membrane::Mesh& mesh, const NodeArrays& p, const std::array<int, 4>& flap) {
  const Vec3 a = node(p, flap[1]);
  return dihedral_angle(a, image_near(mesh, p, flap[2], a), image_near(mesh, p, flap[0], a),
                        image_near(mesh, p, flap[3], a));
}

[[gnu::always_inline]] inline void add(NodeArrays& f, int i, const Vec3& v, double scale) {
  const auto k = static_cast<std::size_t>(i);
  f.x[k] += scale * v[0];
  f.y[k] += scale * v[1];
  f.z[k] += scale * v[2];
}

class HelfrichBending : public Interaction {
public:
  HelfrichBending(double kappa, double h0, BendingMethod method)
      : kappa_(kappa), h0_(h0), method_(method) {}
  [[nodiscard]] std::string name() const override { return "helfrich_bending"; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<HelfrichBending>(kappa_, h0_, method_);
  }
  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override {
    if (method_ == BendingMethod::parabolic) {
      stencils_ = thinshell::FitStencils(mesh, thinshell::Stencil::automatic, 4, "HelfrichBending");
    }
    theta0_.assign(static_cast<std::size_t>(mesh.edge_count()), 0.0);
    if (method_ != BendingMethod::dihedral || h0_ == 0.0) {
      return;
    }
    for (std::size_t e = 0; e < theta0_.size(); ++e) {
      const auto [left, right] = mesh.edge_triangles()[e];
      auto centroid = [&](int t, const Vec3& origin) {
        Vec3 c{};
        for (int v : mesh.triangles()[static_cast<std::size_t>(t)]) {
          const Vec3 x = image_near(mesh, reference, v, origin);
          for (std::size_t k = 0; k < 3; ++k) {
            c[k] += x[k] / 3.0;
          }
        }
        return c;
      };
      const Vec3 origin = node(reference, mesh.edges()[e][0]);
      const Vec3 d = sub(centroid(left, origin), centroid(right, origin));
      theta0_[e] = h0_ * std::sqrt(dot3(d, d));
    }
  }
  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override {
    if (method_ == BendingMethod::meyer) {
      return meyer(mesh, positions, &forces);
    }
    if (method_ == BendingMethod::parabolic) {
      return parabolic(mesh, positions, &forces);
    }
    return method_ == BendingMethod::dihedral ? dihedral<true>(mesh, positions, &forces)
                                              : juelicher<true>(mesh, positions, &forces);
  }
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override {
    if (method_ == BendingMethod::meyer) {
      return meyer(mesh, positions, nullptr);
    }
    if (method_ == BendingMethod::parabolic) {
      return parabolic(mesh, positions, nullptr);
    }
    return method_ == BendingMethod::dihedral ? dihedral<false>(mesh, positions, nullptr)
                                              : juelicher<false>(mesh, positions, nullptr);
  }
  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "HelfrichBending(bending_modulus=" << kappa_ << ", spontaneous_curvature=" << h0_
        << ", method='" << method_name(method_) << "')";
    return out.str();
  }

private:
  template <bool with_forces>
  double dihedral(const membrane::Mesh& mesh, const NodeArrays& p, NodeArrays* f) const {
    const double k_d = std::sqrt(3.0) * kappa_;
    const int euler = mesh.vertex_count() - mesh.edge_count() + mesh.triangle_count();
    double total = 2.0 * std::numbers::pi * kappa_ * euler; // Gauss-Bonnet: the Gaussian term
    const auto& flaps = mesh.dihedrals();
    for (std::size_t e = 0; e < flaps.size(); ++e) {
      const DihedralAngle angle = flap_angle(mesh, p, flaps[e]);
      const double delta = angle.theta - theta0_[e];
      total += k_d * (1.0 - std::cos(delta));
      if constexpr (with_forces) {
        const double scale = -k_d * std::sin(delta);
        for (std::size_t v = 0; v < 4; ++v) {
          add(*f, flaps[e][v], angle.dc[v], scale);
        }
      }
    }
    return total;
  }

  template <bool with_forces>
  double juelicher(const membrane::Mesh& mesh, const NodeArrays& p, NodeArrays* f) const {
    const auto& period = mesh.period();
    const bool periodic = period[0] > 0.0 || period[1] > 0.0 || period[2] > 0.0;
    // A closed cell needs no minimum images: its loops skip them (and their rounding).
    return periodic ? juelicher_pass<with_forces, true>(mesh, p, f)
                    : juelicher_pass<with_forces, false>(mesh, p, f);
  }

  /// Juelicher's energy and its exact gradient in five flat passes over contiguous data:
  /// triangles (unit normal, 1/|N|, vertex areas), edges (dihedral angle from the two stored
  /// normals, M_i), vertices (dE/dM, dE/dA), edges (the angle and length gradients), triangles
  /// (the area gradient). Each triangle's normal is computed once, not once per edge.
  template <bool with_forces, bool periodic>
  double juelicher_pass(const membrane::Mesh& mesh, const NodeArrays& p, NodeArrays* f) const {
    const auto n = static_cast<std::size_t>(mesh.vertex_count());
    const auto& triangles = mesh.triangles();
    const auto& flaps = mesh.dihedrals();
    const auto& sides = mesh.edge_triangles();
    const auto at = [&](int i, const Vec3& origin) {
      if constexpr (periodic) {
        return image_near(mesh, p, i, origin);
      } else {
        (void)origin;
        return node(p, i);
      }
    };
    // Scratch buffers kept between calls (no allocation per step).
    auto& m = scratch_m_;
    auto& area = scratch_area_;
    auto& normal = scratch_triangle_normal_; // unit normal n and 1/|N| per triangle
    auto& edge = scratch_edge_;
    m.assign(n, 0.0);
    area.assign(n, 0.0);
    normal.resize(triangles.size());
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const auto& tri = triangles[t];
      const Vec3 a = node(p, tri[0]);
      const Vec3 big = cross3(sub(at(tri[1], a), a), sub(at(tri[2], a), a));
      const double twice_area = std::sqrt(dot3(big, big));
      const double inverse = 1.0 / twice_area;
      normal[t] = {big[0] * inverse, big[1] * inverse, big[2] * inverse, inverse};
      const double third = twice_area / 6.0;
      for (int v : tri) {
        area[static_cast<std::size_t>(v)] += third;
      }
    }
    edge.resize(flaps.size());
    auto& sine = scratch_sine_;
    auto& cosine = scratch_cosine_;
    sine.resize(flaps.size());
    cosine.resize(flaps.size());
    for (std::size_t e = 0; e < flaps.size(); ++e) {
      // Flap (c, a, b, d): the left triangle holds c (normal N1), the right one d (N2), see
      // dihedral_geometry.hpp; theta = atan2((n1 x n2) . E/|E|, n1 . n2).
      const auto& [c, a, b, d] = flaps[e];
      const auto& n1 = normal[static_cast<std::size_t>(sides[e][0])];
      const auto& n2 = normal[static_cast<std::size_t>(sides[e][1])];
      const Vec3 xa = node(p, a);
      const Vec3 along = sub(at(b, xa), xa);
      const double length = std::sqrt(dot3(along, along));
      const Vec3 unit = {along[0] / length, along[1] / length, along[2] / length};
      const Vec3 u1 = {n1[0], n1[1], n1[2]};
      const Vec3 u2 = {n2[0], n2[1], n2[2]};
      sine[e] = dot3(cross3(u1, u2), unit);
      cosine[e] = dot3(u1, u2);
      // Projections of c - a and d - a on the edge (those of c - b, d - b follow: minus l).
      const double tc = dot3(sub(at(c, xa), xa), unit);
      const double td = dot3(sub(at(d, xa), xa), unit);
      edge[e] = {length, tc, td, unit[0], unit[1], unit[2]};
    }
    // The angles in one vectorised loop (dihedral_geometry.hpp), then M_i.
    auto& angle = scratch_theta_;
    angle.resize(flaps.size());
    dihedral_atan2(sine.data(), cosine.data(), angle.data(), flaps.size());
    for (std::size_t e = 0; e < flaps.size(); ++e) {
      const double contribution = 0.25 * edge[e][0] * angle[e];
      m[static_cast<std::size_t>(flaps[e][1])] += contribution;
      m[static_cast<std::size_t>(flaps[e][2])] += contribution;
    }
    double total = 0.0;
    auto& alpha = scratch_alpha_;
    auto& beta = scratch_beta_;
    alpha.resize(with_forces ? n : 0);
    beta.resize(with_forces ? n : 0);
    for (std::size_t i = 0; i < n; ++i) {
      const double h = m[i] / area[i];
      total += 2.0 * kappa_ * area[i] * (h - h0_) * (h - h0_);
      if constexpr (with_forces) {
        // E_i = 2 kappa (M^2/A - 2 H0 M + H0^2 A): dE_i = alpha dM + beta dA.
        alpha[i] = 4.0 * kappa_ * (h - h0_);
        beta[i] = -2.0 * kappa_ * (h * h - h0_ * h0_);
      }
    }
    if constexpr (with_forces) {
      for (std::size_t e = 0; e < flaps.size(); ++e) {
        const auto& [c, a, b, d] = flaps[e];
        const auto& n1 = normal[static_cast<std::size_t>(sides[e][0])];
        const auto& n2 = normal[static_cast<std::size_t>(sides[e][1])];
        const auto& [length, tc, td, ex, ey, ez] = edge[e];
        const double theta = angle[e];
        const double w =
            0.25 * (alpha[static_cast<std::size_t>(a)] + alpha[static_cast<std::size_t>(b)]);
        // -w d(l theta) = -w (theta dl + l dtheta) with the gradients of dihedral_geometry.hpp:
        // dtheta/dc = -l N1/|N1|^2, dtheta/dd = -l N2/|N2|^2,
        // dtheta/da = -(s1 N1/|N1|^2 + s2 N2/|N2|^2), dtheta/db = t1 N1/|N1|^2 + t2 N2/|N2|^2
        // (s = t - l), and dl/db = -dl/da = E/|E|.
        const double g = w * length;
        const double k1 = n1[3];
        const double k2 = n2[3];
        const double wc = g * length * k1;
        const double wd = g * length * k2;
        const double wa1 = g * (tc - length) * k1;
        const double wa2 = g * (td - length) * k2;
        const double wb1 = -g * tc * k1;
        const double wb2 = -g * td * k2;
        const double wt = w * theta;
        add(*f, c, {n1[0], n1[1], n1[2]}, wc);
        add(*f, d, {n2[0], n2[1], n2[2]}, wd);
        add(*f, a,
            {wa1 * n1[0] + wa2 * n2[0] + wt * ex, wa1 * n1[1] + wa2 * n2[1] + wt * ey,
             wa1 * n1[2] + wa2 * n2[2] + wt * ez},
            1.0);
        add(*f, b,
            {wb1 * n1[0] + wb2 * n2[0] - wt * ex, wb1 * n1[1] + wb2 * n2[1] - wt * ey,
             wb1 * n1[2] + wb2 * n2[2] - wt * ez},
            1.0);
      }
      for (std::size_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        const double w =
            (beta[static_cast<std::size_t>(tri[0])] + beta[static_cast<std::size_t>(tri[1])] +
             beta[static_cast<std::size_t>(tri[2])]) /
            3.0;
        const Vec3 x0 = node(p, tri[0]);
        const std::array<Vec3, 3> x = {x0, at(tri[1], x0), at(tri[2], x0)};
        const Vec3 unit = {normal[t][0], normal[t][1], normal[t][2]};
        // dA/dx_k = (1/2) n x (x_{k+2} - x_{k+1}) (the opposite edge, counter-clockwise).
        for (std::size_t k = 0; k < 3; ++k) {
          const Vec3 g = cross3(unit, sub(x[(k + 2) % 3], x[(k + 1) % 3]));
          add(*f, tri[k], g, -0.5 * w);
        }
      }
    }
    return total;
  }

  double meyer(const membrane::Mesh& mesh, const NodeArrays& p, NodeArrays* f) const {
    const auto n = static_cast<std::size_t>(mesh.vertex_count());
    // Per vertex: mixed area, Laplace-Beltrami of the position, normal, angle sum; then H,
    // K and the Laplace-Beltrami of H with the same cotangent weights (stored per edge).
    std::vector<double> area;
    membrane::mixed_voronoi_areas(mesh, p, area);
    std::vector<double> angle_sum(n, 0.0);
    std::vector<Vec3> laplace(n, Vec3{});
    std::vector<Vec3> normal(n, Vec3{});
    const auto& edges = mesh.edges();
    std::vector<double> weight(edges.size(), 0.0); // cot alpha + cot beta per edge
    // Edge index of each (a, b) pair through the flaps: the weight of edge e comes from the
    // angles opposite to it in its two triangles (at c and at d).
    const auto& flaps = mesh.dihedrals();
    for (std::size_t e = 0; e < flaps.size(); ++e) {
      const auto& [c, a, b, d] = flaps[e];
      const Vec3 xa = node(p, a);
      const Vec3 xb = image_near(mesh, p, b, xa);
      const Vec3 xc = image_near(mesh, p, c, xa);
      const Vec3 xd = image_near(mesh, p, d, xa);
      auto cotangent = [](const Vec3& u, const Vec3& v) {
        const Vec3 w = cross3(u, v);
        return dot3(u, v) / std::sqrt(dot3(w, w));
      };
      weight[e] = cotangent(sub(xa, xc), sub(xb, xc)) + cotangent(sub(xa, xd), sub(xb, xd));
      const Vec3 ab = sub(xb, xa);
      for (std::size_t k = 0; k < 3; ++k) {
        laplace[static_cast<std::size_t>(a)][k] += weight[e] * ab[k];
        laplace[static_cast<std::size_t>(b)][k] -= weight[e] * ab[k];
      }
    }
    for (const auto& tri : mesh.triangles()) {
      const Vec3 x0 = node(p, tri[0]);
      const std::array<Vec3, 3> x = {x0, image_near(mesh, p, tri[1], x0),
                                     image_near(mesh, p, tri[2], x0)};
      const Vec3 nt = cross3(sub(x[1], x[0]), sub(x[2], x[0]));
      std::array<double, 3> angle{};
      for (std::size_t k = 0; k < 3; ++k) {
        const Vec3 u = sub(x[(k + 1) % 3], x[k]);
        const Vec3 v = sub(x[(k + 2) % 3], x[k]);
        angle[k] = std::atan2(std::sqrt(dot3(cross3(u, v), cross3(u, v))), dot3(u, v));
      }
      for (std::size_t k = 0; k < 3; ++k) {
        const auto i = static_cast<std::size_t>(tri[k]);
        angle_sum[i] += angle[k];
        for (std::size_t m = 0; m < 3; ++m) {
          normal[i][m] += nt[m];
        }
      }
    }
    std::vector<double> h(n);
    std::vector<double> gauss(n);
    std::vector<Vec3> unit(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double length = std::sqrt(dot3(normal[i], normal[i]));
      unit[i] = {normal[i][0] / length, normal[i][1] / length, normal[i][2] / length};
      // Delta x = (1/(2A)) sum w (x_j - x_i) = -2 H n.
      h[i] = -dot3(laplace[i], unit[i]) / (4.0 * area[i]);
      gauss[i] = (2.0 * std::numbers::pi - angle_sum[i]) / area[i]; // angle deficit
    }
    std::vector<double> laplace_h(n, 0.0);
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const auto a = static_cast<std::size_t>(edges[e][0]);
      const auto b = static_cast<std::size_t>(edges[e][1]);
      laplace_h[a] += weight[e] * (h[b] - h[a]);
      laplace_h[b] += weight[e] * (h[a] - h[b]);
    }
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      total += 2.0 * kappa_ * area[i] * (h[i] - h0_) * (h[i] - h0_);
      if (f != nullptr) {
        const double delta_h = laplace_h[i] / (2.0 * area[i]);
        const double density =
            2.0 * kappa_ * (delta_h + 2.0 * (h[i] - h0_) * (h[i] * h[i] + h[i] * h0_ - gauss[i]));
        add(*f, static_cast<int>(i), unit[i], density * area[i]);
      }
    }
    return total;
  }

  /// Force-based, on the thin-shell geometry of the parabolic fit (thinshell/parabolic_fit.hpp):
  /// the normal force density of physics-reference.md 2.1 with H, K and Delta_s H from the fit
  /// (Delta_s H by fitting the nodal H like any field), times the mixed Voronoi area.
  double parabolic(const membrane::Mesh& mesh, const NodeArrays& p, NodeArrays* f) const {
    thinshell::fit_geometry(mesh, p, stencils_, thinshell::FitOptions{}, geometry_);
    const auto& g = geometry_;
    double total = 0.0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double h = g.mean_curvature[i];
      total += 2.0 * kappa_ * g.area[i] * (h - h0_) * (h - h0_);
      if (f != nullptr) {
        const double density = 2.0 * kappa_ *
                               (g.laplacian(i, g.mean_curvature) +
                                2.0 * (h - h0_) * (h * h + h * h0_ - g.gaussian_curvature[i]));
        add(*f, static_cast<int>(i), g.normal[i], density * g.area[i]);
      }
    }
    return total;
  }

  static const char* method_name(BendingMethod method) {
    switch (method) {
    case BendingMethod::dihedral:
      return "dihedral";
    case BendingMethod::juelicher:
      return "juelicher";
    case BendingMethod::meyer:
      return "meyer";
    case BendingMethod::parabolic:
      break;
    }
    return "parabolic";
  }

  double kappa_;
  double h0_;
  BendingMethod method_;
  thinshell::FitStencils stencils_;
  mutable thinshell::SurfaceGeometry geometry_;
  std::vector<double> theta0_;
  // Per-call scratch of the Juelicher energy (an interaction belongs to one cell, and a cell's
  // forces are computed by one thread).
  mutable std::vector<double> scratch_m_, scratch_area_, scratch_alpha_, scratch_beta_;
  mutable std::vector<std::array<double, 4>> scratch_triangle_normal_;
  /// Per edge: length, (c - a).e, (d - a).e and the unit edge vector e (theta is in
  /// scratch_theta_).
  mutable std::vector<std::array<double, 6>> scratch_edge_;
  mutable std::vector<double> scratch_sine_, scratch_cosine_, scratch_theta_;
};

} // namespace

std::unique_ptr<Interaction> make_helfrich_bending(double bending_modulus,
                                                   double spontaneous_curvature,
                                                   const std::string& method) {
  require_positive("HelfrichBending", "bending_modulus", bending_modulus);
  require_finite("HelfrichBending", "spontaneous_curvature", spontaneous_curvature);
  BendingMethod chosen{};
  if (method == "dihedral") {
    chosen = BendingMethod::dihedral;
  } else if (method == "juelicher") {
    chosen = BendingMethod::juelicher;
  } else if (method == "meyer") {
    chosen = BendingMethod::meyer;
  } else if (method == "parabolic") {
    chosen = BendingMethod::parabolic;
  } else {
    throw_parameter_error("HelfrichBending", "method", method,
                          "'dihedral', 'juelicher', 'meyer' or 'parabolic'");
  }
  return std::make_unique<HelfrichBending>(bending_modulus, spontaneous_curvature, chosen);
}

} // namespace cortexflow::interactions
