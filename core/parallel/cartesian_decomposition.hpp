#pragma once
// Cartesian block decomposition of the lattice over MPI ranks (DESIGN.md section 5). The lattice
// is split along x and y into a grid of px x py blocks; z is never split, because whole rows
// along z are the unit the LB kernel vectorizes over and closes periodically in cache. Pure
// arithmetic: it needs no MPI, so one rank and every rank count can be tested alone.

#include <array>
#include <vector>

namespace cortexflow::parallel {

struct CartesianDecomposition {
  /// Blocks per axis (grid[2] == 1).
  std::array<int, 3> grid{1, 1, 1};
  /// This rank's position in the grid; rank = coords[0] * grid[1] + coords[1].
  std::array<int, 3> coords{0, 0, 0};
  /// First global node of this rank's block, and its number of nodes per axis.
  std::array<int, 3> offset{0, 0, 0};
  std::array<int, 3> extent{1, 1, 1};
  /// The global lattice.
  std::array<int, 3> global_shape{1, 1, 1};
  /// Rank of the block below (side 0) and above (side 1) along each axis; -1 where there is
  /// no other block: a box face of a non-periodic axis, or an axis that is not split (then a
  /// periodic axis is closed inside the rank).
  std::array<std::array<int, 2>, 3> neighbours{{{-1, -1}, {-1, -1}, {-1, -1}}};

  [[nodiscard]] bool split(int axis) const { return grid[static_cast<std::size_t>(axis)] > 1; }
  [[nodiscard]] int rank_count() const { return grid[0] * grid[1] * grid[2]; }
  /// Offset and extent of the block of the rank at grid coordinates `block_coords`.
  [[nodiscard]] std::array<int, 3> offset_of(const std::array<int, 3>& block_coords) const;
  [[nodiscard]] std::array<int, 3> extent_of(const std::array<int, 3>& block_coords) const;
  [[nodiscard]] std::array<int, 3> coords_of(int rank) const {
    return {rank / grid[1], rank % grid[1], 0};
  }
  /// Grid coordinate along `axis` of the block that holds global node `node` (0 <= node <
  /// global_shape[axis]).
  [[nodiscard]] int block_coordinate(int axis, int node) const;
  /// Rank of the block of grid coordinates `block_coords`.
  [[nodiscard]] int rank_at(const std::array<int, 3>& block_coords) const {
    return block_coords[0] * grid[1] + block_coords[1];
  }
};

/// The ranks of the blocks next to this one (also across an edge or a corner; across the box's
/// faces where the axis is periodic), each once, ascending, without this rank. The relation
/// is symmetric. A cell whose centroid moves by less than a block lands in one of them.
[[nodiscard]] std::vector<int> neighbour_ranks(const CartesianDecomposition& decomposition,
                                               const std::array<bool, 3>& periodic);

/// Splits `global_shape` over `ranks` blocks and returns the block of `rank`. Among the grids
/// px * py = ranks with px <= nx and py <= ny it takes the one with the smallest halo per
/// block (ties: more blocks along x, whose halo planes are contiguous). ParameterError when no
/// such grid exists (too many ranks for the lattice).
/// `splittable[a]` false keeps axis a on one block (the axes of a Lees-Edwards shear).
CartesianDecomposition decompose(const std::array<int, 3>& global_shape,
                                 const std::array<bool, 3>& periodic, int ranks, int rank,
                                 const std::array<bool, 3>& splittable = {true, true, true});

} // namespace cortexflow::parallel
