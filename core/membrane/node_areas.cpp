#include "membrane/node_areas.hpp"

#include "membrane/triangle_edges.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace cortexflow::membrane {

void mixed_voronoi_areas(const Mesh& mesh, const membrane::NodeArrays& positions,
                         std::vector<double>& area) {
  area.assign(static_cast<std::size_t>(mesh.vertex_count()), 0.0);
  using V = std::array<double, 3>;
  auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  for (const auto& tri : mesh.triangles()) {
    const auto e = membrane::triangle_edges(mesh, positions, tri);
    // Corners relative to x0: the edge vectors of the triangle as seen from each corner.
    const std::array<V, 3> x = {V{0.0, 0.0, 0.0}, V{e.ax, e.ay, e.az}, V{e.bx, e.by, e.bz}};
    std::array<V, 3> side{}; // side[k] = x[k+1] - x[k]
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& a = x[k];
      const auto& b = x[(k + 1) % 3];
      side[k] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    }
    const double cross_x = e.ay * e.bz - e.az * e.by;
    const double cross_y = e.az * e.bx - e.ax * e.bz;
    const double cross_z = e.ax * e.by - e.ay * e.bx;
    const double twice_area = std::sqrt(cross_x * cross_x + cross_y * cross_y + cross_z * cross_z);
    // cot of the angle at corner k: (u . v) / |u x v| with u, v the edges leaving k.
    std::array<double, 3> cot{};
    std::array<bool, 3> obtuse_at{};
    for (std::size_t k = 0; k < 3; ++k) {
      const V& out = side[k];
      const V& back = side[(k + 2) % 3];
      const double d = -dot(out, back);
      cot[k] = d / twice_area;
      obtuse_at[k] = d < 0.0;
    }
    const bool obtuse = obtuse_at[0] || obtuse_at[1] || obtuse_at[2];
    for (std::size_t k = 0; k < 3; ++k) {
      double share = 0.0;
      if (!obtuse) {
        const V& next = side[k];               // x_{k+1} - x_k, opposite the angle at x_{k+2}
        const V& previous = side[(k + 2) % 3]; // x_k - x_{k+2}, opposite the angle at x_{k+1}
        share =
            (dot(previous, previous) * cot[(k + 1) % 3] + dot(next, next) * cot[(k + 2) % 3]) / 8.0;
      } else {
        share = obtuse_at[k] ? twice_area / 4.0 : twice_area / 8.0;
      }
      area[static_cast<std::size_t>(tri[k])] += share;
    }
  }
}

} // namespace cortexflow::membrane
