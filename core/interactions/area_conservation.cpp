#include "interactions/area_conservation.hpp"

#include "interactions/dihedral_geometry.hpp"
#include "membrane/triangle_edges.hpp"
#include "utils/errors.hpp"

#include <cmath>
#include <sstream>

namespace cortexflow::interactions {

using membrane::TriangleEdges;

namespace {

/// Corners of a triangle: x0 and x1, x2 as minimum images seen from x0.
std::array<Vec3, 3> corners(const membrane::Mesh& mesh, const NodeArrays& p,
                            const membrane::Triangle& tri) {
  const auto i = static_cast<std::size_t>(tri[0]);
  const Vec3 x0 = {p.x[i], p.y[i], p.z[i]};
  const TriangleEdges e = triangle_edges(mesh, p, tri);
  return {x0, Vec3{x0[0] + e.ax, x0[1] + e.ay, x0[2] + e.az},
          Vec3{x0[0] + e.bx, x0[1] + e.by, x0[2] + e.bz}};
}

double triangle_area(const std::array<Vec3, 3>& x) {
  const Vec3 n = cross3(sub(x[1], x[0]), sub(x[2], x[0]));
  return 0.5 * std::sqrt(dot3(n, n));
}

} // namespace

AreaConservation::AreaConservation(double global_modulus, double local_modulus)
    : global_(global_modulus), local_(local_modulus) {
  require_finite("AreaConservation", "global_modulus", global_);
  require_finite("AreaConservation", "local_modulus", local_);
  if (global_ < 0.0) {
    throw_parameter_error("AreaConservation", "global_modulus", global_, "a finite number >= 0");
  }
  if (local_ < 0.0) {
    throw_parameter_error("AreaConservation", "local_modulus", local_, "a finite number >= 0");
  }
  if (global_ == 0.0 && local_ == 0.0) {
    throw ParameterError("AreaConservation: global_modulus = local_modulus = 0 is not allowed; "
                         "allowed: at least one modulus > 0");
  }
}

std::unique_ptr<Interaction> AreaConservation::for_fragment(const membrane::Mesh& mesh,
                                                            const NodeArrays& reference,
                                                            const NodeArrays& positions,
                                                            const FragmentOrigin& origin) const {
  auto copy = std::make_unique<AreaConservation>(global_, local_);
  copy->prepare(mesh, reference);
  const double parent = origin.parent_mesh.area(origin.parent_positions.to_vertices());
  copy->area0_ = mesh.area(positions.to_vertices()) * (parent > 0.0 ? area0_ / parent : 1.0);
  return copy;
}

void AreaConservation::prepare(const membrane::Mesh& mesh, const NodeArrays& reference) {
  triangle_area0_.resize(static_cast<std::size_t>(mesh.triangle_count()));
  area0_ = 0.0;
  for (std::size_t t = 0; t < triangle_area0_.size(); ++t) {
    triangle_area0_[t] = triangle_area(corners(mesh, reference, mesh.triangles()[t]));
    area0_ += triangle_area0_[t];
  }
}

void AreaConservation::rebase(const membrane::Mesh& mesh, const NodeArrays& reference) {
  const double total = area0_;
  prepare(mesh, reference);
  area0_ = total;
}

template <bool with_forces>
double AreaConservation::run(const membrane::Mesh& mesh, const NodeArrays& p,
                             NodeArrays* forces) const {
  const auto& triangles = mesh.triangles();
  double area = 0.0;
  double local_energy = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const double a = triangle_area(corners(mesh, p, triangles[t]));
    area += a;
    const double d = a - triangle_area0_[t];
    local_energy += 0.5 * local_ * d * d / triangle_area0_[t];
  }
  const double global_difference = area - area0_;
  if constexpr (with_forces) {
    const double global_factor = global_ * global_difference / area0_;
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const auto x = corners(mesh, p, triangles[t]);
      const Vec3 n = cross3(sub(x[1], x[0]), sub(x[2], x[0]));
      const double length = std::sqrt(dot3(n, n));
      const double a = 0.5 * length;
      // dE/dA_t, then the force -dE/dA_t dA_t/dx_k on each corner.
      const double factor = global_factor + local_ * (a - triangle_area0_[t]) / triangle_area0_[t];
      const Vec3 unit = {n[0] / length, n[1] / length, n[2] / length};
      for (std::size_t k = 0; k < 3; ++k) {
        const Vec3 g = cross3(unit, sub(x[(k + 2) % 3], x[(k + 1) % 3]));
        const auto v = static_cast<std::size_t>(triangles[t][k]);
        forces->x[v] -= 0.5 * factor * g[0];
        forces->y[v] -= 0.5 * factor * g[1];
        forces->z[v] -= 0.5 * factor * g[2];
      }
    }
  }
  return 0.5 * global_ * global_difference * global_difference / area0_ + local_energy;
}

double AreaConservation::add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                                    NodeArrays& forces) const {
  return run<true>(mesh, positions, &forces);
}

double AreaConservation::energy(const membrane::Mesh& mesh, const NodeArrays& positions) const {
  return run<false>(mesh, positions, nullptr);
}

std::string AreaConservation::describe() const {
  std::ostringstream out;
  out << "AreaConservation(global_modulus=" << global_ << ", local_modulus=" << local_ << ")";
  return out.str();
}

} // namespace cortexflow::interactions
