#include "thinshell/parabolic_fit.hpp"

#include "membrane/node_areas.hpp"
#include "membrane/triangle_edges.hpp"
#include "utils/errors.hpp"
#include "utils/vector3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace cortexflow::thinshell {

namespace {

/// Unknowns of the quadric h = A xi^2 + B xi eta + C eta^2 + D xi + E eta, and of the quartic
/// that adds the four cubic and five quartic monomials.
constexpr std::size_t quadric_unknowns = 5;
constexpr std::size_t quartic_unknowns = 14;
template <std::size_t M> using Matrix = std::array<double, M * M>;
template <std::size_t M> using Vector = std::array<double, M>;

std::size_t unknowns_of(int order) {
  return order == 4 ? quartic_unknowns : quadric_unknowns;
}

/// The monomials at (xi, eta): A..E first (xi^2, xi eta, eta^2, xi, eta), then xi^3, xi^2 eta,
/// xi eta^2, eta^3, xi^4, xi^3 eta, xi^2 eta^2, xi eta^3, eta^4; and the power of the length
/// scale each carries.
template <std::size_t M> Vector<M> monomials(double xi, double eta) {
  Vector<M> row{};
  row[0] = xi * xi;
  row[1] = xi * eta;
  row[2] = eta * eta;
  row[3] = xi;
  row[4] = eta;
  if constexpr (M == quartic_unknowns) {
    row[5] = row[0] * xi;
    row[6] = row[0] * eta;
    row[7] = row[2] * xi;
    row[8] = row[2] * eta;
    row[9] = row[0] * row[0];
    row[10] = row[0] * row[1];
    row[11] = row[0] * row[2];
    row[12] = row[1] * row[2];
    row[13] = row[2] * row[2];
  }
  return row;
}
constexpr std::array<int, quartic_unknowns> monomial_degree = {2, 2, 2, 1, 1, 3, 3,
                                                               3, 3, 4, 4, 4, 4, 4};

using vector3::cross;
using vector3::dot;
using vector3::normalized;

/// A unit tangent perpendicular to n (along the coordinate axis least aligned with n).
Vec3 any_tangent(const Vec3& n) {
  const Vec3 axis = std::abs(n[0]) < 0.6   ? Vec3{1.0, 0.0, 0.0}
                    : std::abs(n[1]) < 0.6 ? Vec3{0.0, 1.0, 0.0}
                                           : Vec3{0.0, 0.0, 1.0};
  return normalized(cross(n, axis));
}

/// Cholesky factor L (L L^T = a) of a symmetric positive definite matrix of size m <= 14,
/// written out: the fit is small and runs once per node and iteration. False if not positive
/// definite.
template <std::size_t M> bool cholesky(const Matrix<M>& a, Matrix<M>& l) {
  constexpr std::size_t m = M;
  auto at = [](std::size_t i, std::size_t j) { return i * m + j; };
  for (std::size_t j = 0; j < m; ++j) {
    double diagonal = a[at(j, j)];
    for (std::size_t k = 0; k < j; ++k) {
      diagonal -= l[at(j, k)] * l[at(j, k)];
    }
    if (!(diagonal > 0.0)) {
      return false;
    }
    l[at(j, j)] = std::sqrt(diagonal);
    for (std::size_t i = j + 1; i < m; ++i) {
      double value = a[at(i, j)];
      for (std::size_t k = 0; k < j; ++k) {
        value -= l[at(i, k)] * l[at(j, k)];
      }
      l[at(i, j)] = value / l[at(j, j)];
    }
  }
  return true;
}

/// Solves L L^T x = b in place.
template <std::size_t M> void cholesky_solve(const Matrix<M>& l, Vector<M>& b) {
  constexpr std::size_t m = M;
  for (std::size_t i = 0; i < m; ++i) {
    double value = b[i];
    for (std::size_t k = 0; k < i; ++k) {
      value -= l[i * m + k] * b[k];
    }
    b[i] = value / l[i * m + i];
  }
  for (std::size_t ii = m; ii-- > 0;) {
    double value = b[ii];
    for (std::size_t k = ii + 1; k < m; ++k) {
      value -= l[k * m + ii] * b[k];
    }
    b[ii] = value / l[ii * m + ii];
  }
}

template <std::size_t M> double one_norm(const Matrix<M>& a) {
  constexpr std::size_t m = M;
  double largest = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    double sum = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      sum += std::abs(a[i * m + j]);
    }
    largest = std::max(largest, sum);
  }
  return largest;
}

/// The least-squares fit of a node's stencil in a frame (t1, t2, n): the normal equations of
/// the monomials and their Cholesky factor; on request the inverse, for the condition number and
/// the fit operator of nodal fields. Reused for every node (no allocation once warm).
template <std::size_t M> class LocalFit {
public:
  /// Fits h = sum coefficient_a monomial_a over the neighbours `relative` (positions relative to
  /// the node). False if the normal equations are not positive definite.
  bool fit(const std::vector<Vec3>& relative, const Vec3& t1, const Vec3& t2, const Vec3& n,
           double scale) {
    // Coordinates scaled by the mean neighbour distance, so that the condition number measures
    // the stencil's shape, not its size; a monomial of degree p then carries 1 / scale^p.
    power_ = {1.0, 1.0 / scale, 1.0 / (scale * scale), 1.0 / (scale * scale * scale),
              1.0 / (scale * scale * scale * scale)};
    rows_.resize(relative.size());
    normal_matrix_.fill(0.0);
    Vector<M> rhs{};
    for (std::size_t j = 0; j < relative.size(); ++j) {
      const Vec3& d = relative[j];
      rows_[j] = monomials<M>(dot(d, t1) / scale, dot(d, t2) / scale);
      const Vector<M>& row = rows_[j];
      const double h = dot(d, n);
      for (std::size_t a = 0; a < M; ++a) {
        for (std::size_t b = 0; b <= a; ++b) {
          normal_matrix_[a * M + b] += row[a] * row[b];
        }
        rhs[a] += row[a] * h;
      }
    }
    for (std::size_t a = 0; a < M; ++a) {
      for (std::size_t b = a + 1; b < M; ++b) {
        normal_matrix_[a * M + b] = normal_matrix_[b * M + a];
      }
    }
    if (!cholesky<M>(normal_matrix_, factor_)) {
      return false;
    }
    coefficients = rhs;
    cholesky_solve<M>(factor_, coefficients);
    for (std::size_t a = 0; a < M; ++a) {
      coefficients[a] *= power_[static_cast<std::size_t>(monomial_degree[a])];
    }
    return true;
  }

  /// The 1-norm condition number of the last fit's normal equations (computes the inverse).
  double condition() {
    inverse_columns(M);
    return one_norm<M>(normal_matrix_) * one_norm<M>(inverse_);
  }

  /// Appends the rows A..E of the fit operator of the last fit: the weight of each neighbour in
  /// each coefficient (rows A..E of the inverse, which is symmetric: its first five columns).
  void append_operator(std::array<std::vector<double>*, quadric_unknowns> weights) {
    inverse_columns(quadric_unknowns);
    for (const Vector<M>& row : rows_) {
      for (std::size_t a = 0; a < quadric_unknowns; ++a) {
        double value = 0.0;
        for (std::size_t b = 0; b < M; ++b) {
          value += inverse_[b * M + a] * row[b];
        }
        weights[a]->push_back(value * power_[static_cast<std::size_t>(monomial_degree[a])]);
      }
    }
  }

  Vector<M> coefficients{}; ///< A, B, C, D, E, ... (unscaled)

private:
  /// The first `count` columns of the inverse, L^-T L^-1 e_c, substituting all columns at once
  /// (the inner loops run over the columns and vectorise; one column at a time would be a
  /// chain of dependent operations).
  void inverse_columns(std::size_t count) {
    Matrix<M> y{}; // L^-1 e_c, row-major like the factor
    for (std::size_t i = 0; i < M; ++i) {
      for (std::size_t c = 0; c < count; ++c) {
        y[i * M + c] = i == c ? 1.0 : 0.0;
      }
      for (std::size_t k = 0; k < i; ++k) {
        const double l = factor_[i * M + k];
        for (std::size_t c = 0; c < count; ++c) {
          y[i * M + c] -= l * y[k * M + c];
        }
      }
      const double diagonal = 1.0 / factor_[i * M + i];
      for (std::size_t c = 0; c < count; ++c) {
        y[i * M + c] *= diagonal;
      }
    }
    for (std::size_t i = M; i-- > 0;) {
      for (std::size_t c = 0; c < count; ++c) {
        inverse_[i * M + c] = y[i * M + c];
      }
      for (std::size_t k = i + 1; k < M; ++k) {
        const double l = factor_[k * M + i];
        for (std::size_t c = 0; c < count; ++c) {
          inverse_[i * M + c] -= l * inverse_[k * M + c];
        }
      }
      const double diagonal = 1.0 / factor_[i * M + i];
      for (std::size_t c = 0; c < count; ++c) {
        inverse_[i * M + c] *= diagonal;
      }
    }
  }

  std::array<double, 5> power_{};
  std::vector<Vector<M>> rows_;
  Matrix<M> normal_matrix_{}, factor_{}, inverse_{};
};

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

FitStencils::FitStencils(const membrane::Mesh& mesh, Stencil stencil, int order,
                         const std::string& owner)
    : stencil_(order == 4 ? Stencil::two_ring : stencil), order_(order),
      one_offsets_(mesh.one_ring_offsets()), one_nodes_(mesh.one_ring_vertices()) {
  if (order != 2 && order != 4) {
    throw_parameter_error(owner, "fit_order", order,
                          "2 (quadric on the one-ring) or 4 (quartic on the two-ring)");
  }
  if (order == 4 && stencil == Stencil::one_ring) {
    throw ParameterError(owner + ": fit_order = 4 needs the two-ring (14 unknowns); "
                                 "allowed: stencil='auto' or 'two_ring'");
  }
  stencil = stencil_;
  const int needed = static_cast<int>(unknowns_of(order));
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
    if (usable < needed) {
      std::ostringstream value;
      value << "node " << i << " with " << usable << " neighbours in its "
            << (stencil == Stencil::one_ring ? "one-ring" : "two-ring");
      throw_parameter_error(
          owner, "mesh", value.str(),
          "at least " + std::to_string(needed) + " neighbours per node for the fit of order " +
              std::to_string(order) + " (" + std::to_string(needed) + " unknowns)" +
              std::string(stencil == Stencil::one_ring ? "; stencil='auto' uses the two-ring there"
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

namespace {

/// fit_geometry for fits of M unknowns (sizes known at compile time, so the small dense
/// algebra unrolls).
template <std::size_t M>
void fit_all(const membrane::Mesh& mesh, const membrane::NodeArrays& positions,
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
    const auto e = membrane::triangle_edges(mesh, positions, tri);
    const Vec3 twice_area_normal = cross({e.ax, e.ay, e.az}, {e.bx, e.by, e.bz});
    for (int v : tri) {
      auto& target = first_normal[static_cast<std::size_t>(v)];
      for (std::size_t k = 0; k < 3; ++k) {
        target[k] += twice_area_normal[k];
      }
    }
  }

  std::vector<Vec3> relative;
  LocalFit<M> local;
  constexpr std::size_t unknowns = M;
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
    bool use_two_ring = two_ring_only || one_size < static_cast<int>(unknowns);
    double scale = use_two_ring ? gather(stencils.two_ring_offsets(), stencils.two_ring_nodes())
                                : gather(stencils.one_ring_offsets(), stencils.one_ring_nodes());
    Vec3 normal = normalized(first_normal[i]);
    if (!std::isfinite(scale) || !std::isfinite(normal[0])) {
      throw_fit_error(i, "non-finite or coincident node positions");
    }
    Vec3 t1{};
    Vec3 t2{};
    auto ill_conditioned = [&](double condition) {
      std::ostringstream what;
      what << "the parabolic fit is ill-conditioned (condition number " << condition << " > "
           << options.max_condition << ", " << relative.size() << " neighbours)";
      throw_fit_error(i, what.str());
    };
    int iteration = 0;
    double condition = 0.0;
    Vec3 last_tilt{};  // the last re-orientation (tangent vector, radians)
    Vec3 last_slope{}; // the slope vector D t1 + E t2 of the fit before it
    for (;; ++iteration) {
      t1 = any_tangent(normal);
      t2 = cross(normal, t1);
      bool solvable = local.fit(relative, t1, t2, normal, scale);
      if (iteration == 0) {
        // The condition number on the first frame decides the stencil.
        condition = solvable ? local.condition() : std::numeric_limits<double>::infinity();
        if (!(condition <= options.max_condition) && !use_two_ring &&
            stencils.stencil() == Stencil::automatic) {
          use_two_ring = true;
          scale = gather(stencils.two_ring_offsets(), stencils.two_ring_nodes());
          solvable = local.fit(relative, t1, t2, normal, scale);
          condition = solvable ? local.condition() : std::numeric_limits<double>::infinity();
        }
        if (!(condition <= options.max_condition)) {
          ill_conditioned(condition);
        }
      } else if (!solvable) {
        ill_conditioned(std::numeric_limits<double>::infinity());
      }
      const double slope_d = local.coefficients[3];
      const double slope_e = local.coefficients[4];
      if (std::abs(slope_d) < options.slope_tolerance &&
          std::abs(slope_e) < options.slope_tolerance) {
        break;
      }
      if (iteration >= options.max_iterations) {
        // On a strongly distorted stencil the least-squares fit changes with the frame, and the
        // re-orientation may creep instead of contracting; a normal settled to
        // settled_tolerance (a tilt of 1e-3 rad) is still used, anything worse is an error.
        if (std::abs(slope_d) < options.settled_tolerance &&
            std::abs(slope_e) < options.settled_tolerance) {
          break;
        }
        std::ostringstream what;
        what << "the fitted normal does not settle (slopes " << slope_d << ", " << slope_e
             << " after " << iteration << " re-orientations)";
        throw_fit_error(i, what.str());
      }
      // Turn the frame towards the fitted normal (-D, -E, 1) / sqrt(W) and fit again. The
      // slope responds to a tilt by a gain that is 1 for a stencil the quadric fits exactly
      // but can reach 2 on a distorted one (the least-squares fit changes with the frame), where
      // the plain update overshoots and the slopes alternate in sign. The gain is estimated
      // from the last two fits (a secant step along the tangent slope vector) and the tilt
      // divided by it.
      const Vec3 slope = {slope_d * t1[0] + slope_e * t2[0], slope_d * t1[1] + slope_e * t2[1],
                          slope_d * t1[2] + slope_e * t2[2]};
      double gain = 1.0;
      const double last_tilt_squared = dot(last_tilt, last_tilt);
      if (iteration > 0 && last_tilt_squared > 0.0) {
        const Vec3 change = {last_slope[0] - slope[0], last_slope[1] - slope[1],
                             last_slope[2] - slope[2]};
        gain = std::clamp(dot(change, last_tilt) / last_tilt_squared, 0.5, 2.5);
      }
      last_tilt = {slope[0] / gain, slope[1] / gain, slope[2] / gain};
      last_slope = slope;
      normal = normalized(
          {normal[0] - last_tilt[0], normal[1] - last_tilt[1], normal[2] - last_tilt[2]});
    }
    // The converged frame's fit. Its condition number is checked again where the frame needed
    // more than two turns (a distorted stencil; on regular meshes two turns by small slopes
    // change it by O(slope)); its operator serves the nodal fields.
    if (iteration > 2) {
      condition = local.condition();
      if (!(condition <= options.max_condition)) {
        ill_conditioned(condition);
      }
    }
    const double a = local.coefficients[0];
    const double b = local.coefficients[1];
    const double c = local.coefficients[2];
    const double d = local.coefficients[3];
    const double e = local.coefficients[4];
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
    out.condition[i] = condition;
    out.iterations[i] = iteration;
    const auto& offsets = use_two_ring ? stencils.two_ring_offsets() : stencils.one_ring_offsets();
    const auto& nodes = use_two_ring ? stencils.two_ring_nodes() : stencils.one_ring_nodes();
    for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
      out.nodes.push_back(nodes[static_cast<std::size_t>(k)]);
    }
    local.append_operator(
        {&out.weight_a, &out.weight_b, &out.weight_c, &out.weight_d, &out.weight_e});
    out.offsets[i + 1] = static_cast<int>(out.nodes.size());
  }
}

} // namespace

void fit_geometry(const membrane::Mesh& mesh, const membrane::NodeArrays& positions,
                  const FitStencils& stencils, const FitOptions& options, SurfaceGeometry& out) {
  if (stencils.order() == 4) {
    fit_all<quartic_unknowns>(mesh, positions, stencils, options, out);
  } else {
    fit_all<quadric_unknowns>(mesh, positions, stencils, options, out);
  }
}

} // namespace cortexflow::thinshell
