#pragma once
// The inner sweep of cf.suspensions.fill (python_bindings/cortexflow/suspensions.py): rigid cells
// of several shapes, each a set of body-frame sample nodes and a tabulated signed distance of its
// surface, are pushed apart where a node comes closer than the gap to another cell's surface or
// to the region's walls. One call evaluates every such violation and returns, per cell, the
// translation and rotation vector that resolve them (the violations' pushes averaged with their
// depths as weights) and the deepest violation. Growth, placement and the tables' construction
// stay in Python; this is the part that scales with cells x nodes x neighbours.
#include "geometry/shapes.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace cortexflow::suspensions {

/// A scalar field on a regular grid: node (i, j, k) at origin + (i, j, k) * spacing, values in
/// C order (k fastest). Trilinear interpolation; outside the grid the nearest edge value.
struct GridField {
  std::array<int, 3> counts{0, 0, 0};
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  std::vector<double> values;

  /// Checks counts, spacing and size (ParameterError naming `name`).
  void validate(const char* name) const;
  [[nodiscard]] double at(double x, double y, double z) const;
};

/// One cell shape: sample nodes in the body frame (x, y, z per node) and the signed distance of
/// its surface (negative inside) with its gradient, on grids in the body frame.
struct PackingShape {
  std::vector<double> samples;
  GridField distance;
  std::array<GridField, 3> gradient;
  double radius = 0.0; ///< the largest distance of a sample node from the body origin
};

/// The walls: their signed distance (positive in the region) and its gradient tabulated over
/// the box, exact within `exact_below` of them (the box's closed faces, the region's shape, the
/// faces of the solid lattice nodes' cells, the distance grid being the lattice).
struct PackingWalls {
  GridField distance;
  std::array<GridField, 3> gradient;
  std::array<double, 3> box{0.0, 0.0, 0.0};
  std::array<bool, 3> periodic{true, true, true};
  double exact_below = 0.0;
  std::shared_ptr<const geometry::Shape> region; ///< null: none
  /// Per node of the distance grid the lattice indices (i, j, k blocks, C order) of its nearest
  /// solid lattice node, -1 where there is none; empty: no solid nodes.
  std::vector<std::int32_t> nearest_solid;
  double agrid = 1.0;

  /// The signed distance at a point (see above).
  [[nodiscard]] double distance_at(const std::array<double, 3>& point) const;
};

struct Pushes {
  std::vector<double> translation; ///< 3 per cell
  std::vector<double> rotation;    ///< 3 per cell, rotation vectors
  double deepest = 0.0;            ///< the deepest violation of the gap (0: none)
};

/// The pushes for cells of `kinds` (index into `shapes`) at `centres` (3 per cell) with
/// `rotations` (9 per cell, row-major body-to-world), each scaled by its `scales` entry about its
/// centre, for the candidate `pairs` (2 per pair, each pair once) and the walls. Cells from index
/// `fixed_from` on are fixed obstacles (cells already in the system): they push the others but
/// are not checked against the walls (their pushes are returned and ignored by the caller).
/// ParameterError for inconsistent sizes or indices.
[[nodiscard]] Pushes packing_pushes(const std::vector<PackingShape>& shapes,
                                    const PackingWalls& walls, const std::vector<int>& kinds,
                                    const std::vector<double>& centres,
                                    const std::vector<double>& rotations,
                                    const std::vector<double>& scales, double gap,
                                    const std::vector<std::int64_t>& pairs, std::size_t fixed_from);

} // namespace cortexflow::suspensions
