#pragma once
// The two edge vectors of a mesh triangle from a cell's node arrays, as minimum images along
// the periodic axes of the mesh: shared by every interaction that works per triangle.

#include "membrane/mesh.hpp"
#include "membrane/node_arrays.hpp"

namespace cortexflow::membrane {

/// The two edge vectors a = x1 - x0 and b = x2 - x0 of a triangle.
struct TriangleEdges {
  double ax, ay, az, bx, by, bz;
};

inline TriangleEdges triangle_edges(const Mesh& mesh, const NodeArrays& p, const Triangle& tri) {
  const auto& period = mesh.period();
  const auto i = static_cast<std::size_t>(tri[0]);
  const auto j = static_cast<std::size_t>(tri[1]);
  const auto k = static_cast<std::size_t>(tri[2]);
  return {minimum_image(p.x[j] - p.x[i], period[0]), minimum_image(p.y[j] - p.y[i], period[1]),
          minimum_image(p.z[j] - p.z[i], period[2]), minimum_image(p.x[k] - p.x[i], period[0]),
          minimum_image(p.y[k] - p.y[i], period[1]), minimum_image(p.z[k] - p.z[i], period[2])};
}

/// The same without minimum images, for a mesh that is not closed through a periodic axis.
inline TriangleEdges plain_triangle_edges(const NodeArrays& p, const Triangle& tri) {
  const auto i = static_cast<std::size_t>(tri[0]);
  const auto j = static_cast<std::size_t>(tri[1]);
  const auto k = static_cast<std::size_t>(tri[2]);
  return {p.x[j] - p.x[i], p.y[j] - p.y[i], p.z[j] - p.z[i],
          p.x[k] - p.x[i], p.y[k] - p.y[i], p.z[k] - p.z[i]};
}

/// Whether any axis of the mesh is periodic (its triangles need minimum images).
inline bool closed_through_period(const Mesh& mesh) {
  const auto& period = mesh.period();
  return period[0] > 0.0 || period[1] > 0.0 || period[2] > 0.0;
}

/// triangle_edges for a mesh with periodic axes, plain_triangle_edges otherwise (`periodic`
/// is loop-invariant: the compiler splits the loop on it).
inline TriangleEdges triangle_edges(const Mesh& mesh, const NodeArrays& p, const Triangle& tri,
                                    bool periodic) {
  return periodic ? triangle_edges(mesh, p, tri) : plain_triangle_edges(p, tri);
}

} // namespace cortexflow::membrane
