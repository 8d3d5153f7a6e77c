#pragma once
// The area a triangulated surface assigns to each node: the "mixed Voronoi" area of Meyer,
// Desbrun, Schröder & Barr (Visualization and Mathematics III, 2003, fig. 4): the Voronoi part of
// each non-obtuse triangle, (|x_k+2 - x_k|^2 cot(angle at x_k+1) + |x_k+1 - x_k|^2 cot(angle at
// x_k+2)) / 8, and for an obtuse triangle half its area at the obtuse corner and a quarter at the
// other two. The node areas tile the surface: they sum to its area (to round-off).

#include "membrane/mesh.hpp"
#include "membrane/node_arrays.hpp"

#include <vector>

namespace cortexflow::membrane {

/// Mixed Voronoi area of every node of `positions` (minimum images along periodic mesh axes).
void mixed_voronoi_areas(const Mesh& mesh, const membrane::NodeArrays& positions,
                         std::vector<double>& area);

} // namespace cortexflow::membrane
