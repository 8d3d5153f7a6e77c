#pragma once
// A block of the lattice with a halo layer around it. Nodes are stored with z fastest, then
// y, then x (C order, as NumPy's (nx, ny, nz) arrays), padded by `halo` nodes on each side.
// Along z, rows are further padded so that interior node z = 0 of every row starts at a 64-byte
// boundary (with 64-byte aligned arrays): the kernel's row loads are then aligned vector loads.
// A single process owns one block covering the whole lattice; the MPI decomposition gives
// each rank its own block and only adds the exchange of the halo (DESIGN.md section 5).

#include <array>
#include <cstdint>

namespace cortexflow::lb {

using Index = std::int64_t;

class LatticeBlock {
public:
  /// Nodes per 64-byte line in double precision: the row alignment unit.
  static constexpr int alignment_nodes = 8;

  /// `interior` nodes per axis (each >= 1) and `halo` layers (>= 1) on every side.
  explicit LatticeBlock(const std::array<int, 3>& interior, int halo = 1);

  [[nodiscard]] const std::array<int, 3>& interior() const { return interior_; }
  /// Number of padded nodes (a multiple of alignment_nodes): the length of one population
  /// array.
  [[nodiscard]] Index padded_count() const { return padded_count_; }
  [[nodiscard]] Index interior_count() const {
    return Index{interior_[0]} * interior_[1] * interior_[2];
  }
  /// Linear index of the node with interior coordinates (x, y, z); the halo has coordinates
  /// -halo .. -1 and n .. n + halo - 1.
  [[nodiscard]] Index index(int x, int y, int z) const {
    return (Index{x + halo_} * padded_[1] + (y + halo_)) * padded_[2] + (z + z_front_);
  }

private:
  std::array<int, 3> interior_;
  std::array<int, 3> padded_{};
  int halo_;
  int z_front_ = 0; ///< storage slots before interior z = 0 in a row (>= halo, aligned)
  Index stride_x_ = 0;
  Index stride_y_ = 0;
  Index padded_count_ = 0;
};

} // namespace cortexflow::lb
