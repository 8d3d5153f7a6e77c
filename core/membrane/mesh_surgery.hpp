#pragma once
// Mesh surgery: cutting a closed triangle mesh into two pieces and closing each opening with a
// cap (DESIGN.md section 3, membrane/), the topological half of a fragmentation
// (membrane/fragmentation.hpp). The cut removes the band of triangles whose corners lie on
// both sides; each side keeps the triangles whose corners all lie on it, and its boundary must
// be one simple loop. The cap is a low dome over that loop: for loops of 8 or more nodes an
// inner ring of half as many nodes at half the loop's radius, then a fan to an apex; smaller
// loops get the fan alone. The dome rises outwards (by default by half the loop radius, so that
// no cap triangle lies flat against the rim, which a flat disc would fold at a right angle).

#include "membrane/mesh.hpp"

#include <array>
#include <vector>

namespace cortexflow::membrane {

/// One side of a cut mesh, in its own vertex numbering.
struct MeshPiece {
  /// The parent vertex of each of the piece's vertices (the cap's new ones: the rim vertex
  /// nearest to them), and whether it is new.
  std::vector<int> parent_vertex;
  std::vector<char> new_vertex;
  std::vector<Triangle> triangles;
  /// The rim (boundary loop) in the piece's numbering, in the direction its edges run in the
  /// piece's triangles; empty once closed.
  std::vector<int> rim;
  /// The vertices of the rim and of the cap after close_piece().
  std::vector<int> remade;
  /// After close_piece(): the rim's mean radius, and for each new vertex how far it moves
  /// when the dome's height changes by one rim radius (the dome's volume is linear in it).
  double rim_radius = 0.0;
  /// After close_piece(): the area of the dome's base loop projected on its normal (the volume
  /// a collar adds per unit length).
  double rim_area = 0.0;
  std::vector<std::pair<int, Vertex>> rise;
};

/// Cuts `mesh` (closed in space, not through a periodic axis) between the vertices with
/// side[v] == 0 and those with side[v] == 1. Vertices left without a triangle of their side are
/// dropped; a vertex where the kept triangles of its side touch in two fans (a bow-tie) moves
/// to the other side, a few times at most. SimulationError, saying which, if a side keeps no
/// triangle or its boundary is not one simple loop.
std::array<MeshPiece, 2> cut_mesh(const Mesh& mesh, const std::vector<char>& side);

/// The centroid of the vertices `loop` and the vector area of the loop about it (half the sum
/// of the cross products of consecutive vertices, relative to the centroid; it points along the
/// right-hand normal of the loop's direction).
[[nodiscard]] std::pair<Vertex, Vertex> loop_centre_and_area(const std::vector<int>& loop,
                                                             const std::vector<Vertex>& positions);

/// Closes the rim of `piece` with a dome of height `relative_height` rim radii (see above) and
/// appends the new vertices' positions to `positions` (the piece's current positions on entry,
/// one per old vertex). With `collar_rings` > 0 the dome sits on a collar: that many copies of
/// the rim, `collar_length` long in all, moved outwards along the opening's normal (a prism
/// that gives back the volume of a long removed span, which a dome alone could not without
/// becoming a spike), drawn in linearly to `collar_taper` times the rim's size at its top (a
/// thinner collar gives back more area per volume, as the thin span removed had).
void close_piece(MeshPiece& piece, std::vector<Vertex>& positions, double relative_height = 0.5,
                 int collar_rings = 0, double collar_length = 0.0, double collar_taper = 1.0);

/// Surface area of the triangles `triangles` at `positions`.
[[nodiscard]] double surface_area(const std::vector<Triangle>& triangles,
                                  const std::vector<Vertex>& positions);

/// Enclosed volume of the closed triangles `triangles` at `positions`.
[[nodiscard]] double enclosed_volume(const std::vector<Triangle>& triangles,
                                     const std::vector<Vertex>& positions);

} // namespace cortexflow::membrane
