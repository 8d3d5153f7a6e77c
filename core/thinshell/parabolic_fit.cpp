#include "thinshell/parabolic_fit.hpp"

#include "interactions/triangle_edges.hpp"
#include "membrane/node_areas.hpp"
#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace cortexflow::thinshell {

namespace {

constexpr int fit_unknowns = 5; // A, B, C, D, E of h = A xi^2 + B xi eta + C eta^2 + D xi + E eta

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& a) {
  const double length = std::sqrt(dot(a, a));
  return {a[0] / length, a[1] / length, a[2] / length};
}

/// A unit tangent perpendicular to n (along the coordinate axis least aligned with n).
Vec3 any_tangent(const Vec3& n) {
  const Vec3 axis = std::abs(n[0]) < 0.6   ? Vec3{1.0, 0.0, 0.0}
                    : std::abs(n[1]) < 0.6 ? Vec3{0.0, 1.0, 0.0}
                                           : Vec3{0.0, 0.0, 1.0};
  return normalized(cross(n, axis));
}

using Matrix5 = std::array<std::array<double, fit_unknowns>, fit_unknowns>;
using Vector5 = std::array<double, fit_unknowns>;

/// The inverse of a symmetric positive definite 5x5 matrix by Cholesky factorisation (written
/// out: the fit is small and runs once per node and iteration). False if not positive definite.
bool invert_spd(const Matrix5& a, Matrix5& inverse) {
  Matrix5 l{};
  for (std::size_t j = 0; j < fit_unknowns; ++j) {
    double diagonal = a[j][j];
    for (std::size_t k = 0; k < j; ++k) {
      diagonal -= l[j][k] * l[j][k];
    }
    if (!(diagonal > 0.0)) {
      return false;
    }
    l[j][j] = std::sqrt(diagonal);
    for (std::size_t i = j + 1; i < fit_unknowns; ++i) {
      double value = a[i][j];
      for (std::size_t k = 0; k < j; ++k) {
        value -= l[i][k] * l[j][k];
      }
      l[i][j] = value / l[j][j];
    }
  }
  for (std::size_t column = 0; column < fit_unknowns; ++column) {
    Vector5 y{};
    for (std::size_t i = 0; i < fit_unknowns; ++i) { // L y = e_column
      double value = i == column ? 1.0 : 0.0;
      for (std::size_t k = 0; k < i; ++k) {
        value -= l[i][k] * y[k];
      }
      y[i] = value / l[i][i];
    }
    for (std::size_t ii = fit_unknowns; ii-- > 0;) { // L^T x = y
      double value = y[ii];
      for (std::size_t k = ii + 1; k < fit_unknowns; ++k) {
        value -= l[k][ii] * inverse[k][column];
      }
      inverse[ii][column] = value / l[ii][ii];
    }
  }
  return true;
}

double one_norm(const Matrix5& a) {
  double largest = 0.0;
  for (std::size_t j = 0; j < fit_unknowns; ++j) {
    double sum = 0.0;
    for (std::size_t i = 0; i < fit_unknowns; ++i) {
      sum += std::abs(a[i][j]);
    }
    largest = std::max(largest, sum);
  }
  return largest;
}

/// One least-squares fit of a stencil in the frame (t1, t2, n).
struct Fit {
  Vector5 coefficients{}; // A, B, C, D, E (unscaled)
  double condition = std::numeric_limits<double>::infinity();
  bool solvable = false;
};

/// Fits h over the stencil; with `operator_out`, also the fit operator (row X: the weights of
/// coefficient X, one per neighbour) for nodal fields.
Fit fit_stencil(const std::vector<Vec3>& relative, const Vec3& t1, const Vec3& t2, const Vec3& n,
                double scale, std::array<std::vector<double>, fit_unknowns>* operator_out) {
  Matrix5 normal_matrix{};
  Vector5 rhs{};
  auto row_of = [&](const Vec3& d) {
    // Coordinates scaled by the mean neighbour distance, so that the condition number measures
    // the stencil's shape, not its size.
    const double xi = dot(d, t1) / scale;
    const double eta = dot(d, t2) / scale;
    return Vector5{xi * xi, xi * eta, eta * eta, xi, eta};
  };
  for (const Vec3& d : relative) {
    const Vector5 row = row_of(d);
    const double h = dot(d, n);
    for (std::size_t a = 0; a < fit_unknowns; ++a) {
      for (std::size_t b = 0; b < fit_unknowns; ++b) {
        normal_matrix[a][b] += row[a] * row[b];
      }
      rhs[a] += row[a] * h;
    }
  }
  Fit fit;
  Matrix5 inverse{};
  if (!invert_spd(normal_matrix, inverse)) {
    return fit;
  }
  fit.condition = one_norm(normal_matrix) * one_norm(inverse);
  fit.solvable = std::isfinite(fit.condition);
  // Undo the scaling: quadratic coefficients / scale^2, slopes / scale.
  const Vector5 unscale = {1.0 / (scale * scale), 1.0 / (scale * scale), 1.0 / (scale * scale),
                           1.0 / scale, 1.0 / scale};
  for (std::size_t a = 0; a < fit_unknowns; ++a) {
    double value = 0.0;
    for (std::size_t b = 0; b < fit_unknowns; ++b) {
      value += inverse[a][b] * rhs[b];
    }
    fit.coefficients[a] = value * unscale[a];
  }
  if (operator_out != nullptr) {
    for (std::size_t a = 0; a < fit_unknowns; ++a) {
      auto& weights = (*operator_out)[a];
      weights.resize(relative.size());
      for (std::size_t j = 0; j < relative.size(); ++j) {
        const Vector5 row = row_of(relative[j]);
        double value = 0.0;
        for (std::size_t b = 0; b < fit_unknowns; ++b) {
          value += inverse[a][b] * row[b];
        }
        weights[j] = value * unscale[a];
      }
    }
  }
  return fit;
}

[[noreturn]] void throw_fit_error(std::size_t node, const std::string& what) {
  std::ostringstream message;
  message << "thin-shell fit: node " << node << ": " << what
          << "; the mesh is degenerate there (refine it, or stop the run before it tangles)";
  throw SimulationError(message.str());
}

} // namespace

Stencil parse_stencil(const std::string& owner, const std::string& name) {
  if (name == "auto") {
    return Stencil::automatic;
  }
  if (name == "one_ring") {
    return Stencil::one_ring;
  }
  if (name == "two_ring") {
    return Stencil::two_ring;
  }
  throw_parameter_error(owner, "stencil", name, "'auto', 'one_ring' or 'two_ring'");
}

FitStencils::FitStencils(const membrane::Mesh& mesh, Stencil stencil, const std::string& owner)
    : stencil_(stencil), one_offsets_(mesh.one_ring_offsets()),
      one_nodes_(mesh.one_ring_vertices()) {
  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  two_offsets_.assign(n + 1, 0);
  std::vector<int> mark(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    mark[i] = static_cast<int>(i);
    for (int k = one_offsets_[i]; k < one_offsets_[i + 1]; ++k) {
      const int j = one_nodes_[static_cast<std::size_t>(k)];
      if (mark[static_cast<std::size_t>(j)] != static_cast<int>(i)) {
        mark[static_cast<std::size_t>(j)] = static_cast<int>(i);
        two_nodes_.push_back(j);
      }
    }
    for (int k = one_offsets_[i]; k < one_offsets_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(one_nodes_[static_cast<std::size_t>(k)]);
      for (int m = one_offsets_[j]; m < one_offsets_[j + 1]; ++m) {
        const int l = one_nodes_[static_cast<std::size_t>(m)];
        if (mark[static_cast<std::size_t>(l)] != static_cast<int>(i)) {
          mark[static_cast<std::size_t>(l)] = static_cast<int>(i);
          two_nodes_.push_back(l);
        }
      }
    }
    two_offsets_[i + 1] = static_cast<int>(two_nodes_.size());
    const int one_size = one_offsets_[i + 1] - one_offsets_[i];
    const int two_size = two_offsets_[i + 1] - two_offsets_[i];
    const int usable = stencil == Stencil::one_ring ? one_size : two_size;
    if (usable < fit_unknowns) {
      std::ostringstream value;
      value << "node " << i << " with " << usable << " neighbours in its "
            << (stencil == Stencil::one_ring ? "one-ring" : "two-ring");
      throw_parameter_error(owner, "mesh", value.str(),
                            "at least 5 neighbours per node for the parabolic fit (5 unknowns)" +
                                std::string(stencil == Stencil::one_ring
                                                ? "; stencil='auto' uses the two-ring there"
                                                : ""));
    }
  }
}

std::array<double, 2> SurfaceGeometry::gradient(std::size_t i,
                                                const std::vector<double>& field) const {
  double d = 0.0;
  double e = 0.0;
  const double center = field[i];
  for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double difference = field[static_cast<std::size_t>(nodes[kk])] - center;
    d += weight_d[kk] * difference;
    e += weight_e[kk] * difference;
  }
  return {d, e};
}

double SurfaceGeometry::laplacian(std::size_t i, const std::vector<double>& field) const {
  // phi_xixi + phi_etaeta = 2 A + 2 C; the Christoffel terms vanish at the node (D = E = 0).
  double sum = 0.0;
  const double center = field[i];
  for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    sum +=
        2.0 * (weight_a[kk] + weight_c[kk]) * (field[static_cast<std::size_t>(nodes[kk])] - center);
  }
  return sum;
}

void fit_geometry(const membrane::Mesh& mesh, const interactions::NodeArrays& positions,
                  const FitStencils& stencils, const FitOptions& options, SurfaceGeometry& out) {
  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  const auto& period = mesh.period();
  out.normal.assign(n, Vec3{});
  out.tangent1.assign(n, Vec3{});
  out.tangent2.assign(n, Vec3{});
  out.c11.assign(n, 0.0);
  out.c12.assign(n, 0.0);
  out.c22.assign(n, 0.0);
  out.mean_curvature.assign(n, 0.0);
  out.gaussian_curvature.assign(n, 0.0);
  out.condition.assign(n, 0.0);
  out.iterations.assign(n, 0);
  out.offsets.assign(n + 1, 0);
  out.nodes.clear();
  out.weight_a.clear();
  out.weight_b.clear();
  out.weight_c.clear();
  out.weight_d.clear();
  out.weight_e.clear();
  membrane::mixed_voronoi_areas(mesh, positions, out.area);

  // First normals: the area-weighted normals of the triangles at each node.
  std::vector<Vec3> first_normal(n, Vec3{});
  for (const auto& tri : mesh.triangles()) {
    const auto e = interactions::triangle_edges(mesh, positions, tri);
    const Vec3 twice_area_normal = cross({e.ax, e.ay, e.az}, {e.bx, e.by, e.bz});
    for (int v : tri) {
      auto& target = first_normal[static_cast<std::size_t>(v)];
      for (std::size_t k = 0; k < 3; ++k) {
        target[k] += twice_area_normal[k];
      }
    }
  }

  std::vector<Vec3> relative;
  std::array<std::vector<double>, fit_unknowns> fit_operator;
  for (std::size_t i = 0; i < n; ++i) {
    auto gather = [&](const std::vector<int>& offsets, const std::vector<int>& nodes) {
      relative.clear();
      double scale = 0.0;
      for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(nodes[static_cast<std::size_t>(k)]);
        const Vec3 d = {membrane::minimum_image(positions.x[j] - positions.x[i], period[0]),
                        membrane::minimum_image(positions.y[j] - positions.y[i], period[1]),
                        membrane::minimum_image(positions.z[j] - positions.z[i], period[2])};
        relative.push_back(d);
        scale += std::sqrt(dot(d, d));
      }
      return scale / static_cast<double>(relative.size());
    };
    const bool two_ring_only = stencils.stencil() == Stencil::two_ring;
    const int one_size = stencils.one_ring_offsets()[i + 1] - stencils.one_ring_offsets()[i];
    bool use_two_ring = two_ring_only || one_size < fit_unknowns;
    double scale = use_two_ring ? gather(stencils.two_ring_offsets(), stencils.two_ring_nodes())
                                : gather(stencils.one_ring_offsets(), stencils.one_ring_nodes());
    Vec3 normal = normalized(first_normal[i]);
    if (!std::isfinite(scale) || !std::isfinite(normal[0])) {
      throw_fit_error(i, "non-finite or coincident node positions");
    }
    Vec3 t1{};
    Vec3 t2{};
    Fit fit;
    int iteration = 0;
    for (;; ++iteration) {
      t1 = any_tangent(normal);
      t2 = cross(normal, t1);
      fit = fit_stencil(relative, t1, t2, normal, scale, nullptr);
      if ((!fit.solvable || fit.condition > options.max_condition) && !use_two_ring &&
          stencils.stencil() == Stencil::automatic) {
        use_two_ring = true;
        scale = gather(stencils.two_ring_offsets(), stencils.two_ring_nodes());
        fit = fit_stencil(relative, t1, t2, normal, scale, nullptr);
      }
      if (!fit.solvable || fit.condition > options.max_condition) {
        std::ostringstream what;
        what << "the parabolic fit is ill-conditioned (condition number " << fit.condition << " > "
             << options.max_condition << ", " << relative.size() << " neighbours)";
        throw_fit_error(i, what.str());
      }
      const double slope_d = fit.coefficients[3];
      const double slope_e = fit.coefficients[4];
      if (std::abs(slope_d) < options.slope_tolerance &&
          std::abs(slope_e) < options.slope_tolerance) {
        break;
      }
      if (iteration >= options.max_iterations) {
        std::ostringstream what;
        what << "the fitted normal does not settle (slopes " << slope_d << ", " << slope_e
             << " after " << iteration << " re-orientations)";
        throw_fit_error(i, what.str());
      }
      // Turn the frame to the fitted normal (-D, -E, 1) / sqrt(W) and fit again.
      normal = normalized({normal[0] - slope_d * t1[0] - slope_e * t2[0],
                           normal[1] - slope_d * t1[1] - slope_e * t2[1],
                           normal[2] - slope_d * t1[2] - slope_e * t2[2]});
    }
    // The converged frame's fit operator, for the nodal fields.
    fit = fit_stencil(relative, t1, t2, normal, scale, &fit_operator);
    const auto [a, b, c, d, e] = fit.coefficients;
    // physics-reference.md 1.3 step 5: c_ab = -h_ab / sqrt(W), H = g^ab c_ab / 2, K = det c / W.
    const double w = 1.0 + d * d + e * e;
    const double root_w = std::sqrt(w);
    const double c11 = -2.0 * a / root_w;
    const double c12 = -b / root_w;
    const double c22 = -2.0 * c / root_w;
    const double g11_inverse = (1.0 + e * e) / w;
    const double g12_inverse = -d * e / w;
    const double g22_inverse = (1.0 + d * d) / w;
    out.normal[i] = normal;
    out.tangent1[i] = t1;
    out.tangent2[i] = t2;
    out.c11[i] = c11;
    out.c12[i] = c12;
    out.c22[i] = c22;
    out.mean_curvature[i] = 0.5 * (g11_inverse * c11 + 2.0 * g12_inverse * c12 + g22_inverse * c22);
    out.gaussian_curvature[i] = (c11 * c22 - c12 * c12) / w;
    out.condition[i] = fit.condition;
    out.iterations[i] = iteration;
    const auto& offsets = use_two_ring ? stencils.two_ring_offsets() : stencils.one_ring_offsets();
    const auto& nodes = use_two_ring ? stencils.two_ring_nodes() : stencils.one_ring_nodes();
    for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
      const auto column = static_cast<std::size_t>(k - offsets[i]);
      out.nodes.push_back(nodes[static_cast<std::size_t>(k)]);
      out.weight_a.push_back(fit_operator[0][column]);
      out.weight_b.push_back(fit_operator[1][column]);
      out.weight_c.push_back(fit_operator[2][column]);
      out.weight_d.push_back(fit_operator[3][column]);
      out.weight_e.push_back(fit_operator[4][column]);
    }
    out.offsets[i + 1] = static_cast<int>(out.nodes.size());
  }
}

} // namespace cortexflow::thinshell
