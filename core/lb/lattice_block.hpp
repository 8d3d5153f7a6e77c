#pragma once
// A block of the lattice with a halo layer around it. Nodes are stored with z fastest, then
// y, then x (C order, as NumPy's (nx, ny, nz) arrays), padded by `halo` nodes on each side.
// Along z, rows are further padded so that interior node z = 0 of every row starts at a 64-byte
// boundary (with 64-byte aligned arrays): the kernel's row loads are then aligned vector loads.
// A single process owns one block covering the whole lattice; under MPI each rank owns the
// block of its part of the Cartesian decomposition (parallel/cartesian_decomposition.hpp),
// placed at `offset` in the global lattice, and the halo is exchanged (lb/halo_exchange.hpp).

#include <array>
#include <cstdint>

namespace cortexflow::lb {

using Index = std::int64_t;

class LatticeBlock {
public:
  /// Bytes of a cache line (and of an AVX-512 vector): rows start at this alignment.
  static constexpr int alignment_bytes = 64;

  /// `interior` nodes per axis (each >= 1) and `halo` layers (>= 1) on every side; the block
  /// starts at global node `offset` of a lattice of `global_shape` nodes (default: the block
  /// is the whole lattice).
  /// `value_size` is the bytes of one population value (8 for double, 4 for float): rows are
  /// aligned to alignment_bytes in that precision, so that every vector load of a row is one
  /// cache line, not a split across two.
  explicit LatticeBlock(const std::array<int, 3>& interior, int halo = 1,
                        const std::array<int, 3>& offset = {0, 0, 0},
                        const std::array<int, 3>& global_shape = {0, 0, 0}, int value_size = 8);

  [[nodiscard]] const std::array<int, 3>& interior() const { return interior_; }
  [[nodiscard]] const std::array<int, 3>& offset() const { return offset_; }
  [[nodiscard]] const std::array<int, 3>& global_shape() const { return global_shape_; }
  /// Global C-order index of the node (x, y, 0) of this block (interior coordinates): the key
  /// of the thermal noise, the same for every decomposition.
  [[nodiscard]] Index global_row_start(int x, int y) const {
    return (Index{x + offset_[0]} * global_shape_[1] + (y + offset_[1])) * global_shape_[2];
  }
  /// Number of padded nodes (a multiple of the row alignment): the length of one population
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
  std::array<int, 3> offset_;
  std::array<int, 3> global_shape_;
  std::array<int, 3> padded_{};
  int halo_;
  int z_front_ = 0; ///< storage slots before interior z = 0 in a row (>= halo, aligned)
  Index padded_count_ = 0;
};

} // namespace cortexflow::lb
