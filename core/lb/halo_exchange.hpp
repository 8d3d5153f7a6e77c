#pragma once
// Halo exchange of push streaming between the blocks of the MPI decomposition.
//
// The kernel pushes the populations that leave a block across a split axis into the block's
// halo planes. Those slots belong to the neighbour: the populations with c_a = +1 in the halo
// plane above (a = n_a) go to the neighbour above, into its first plane (a = 0), and those with
// c_a = -1 in the halo plane below (a = -1) to the neighbour below, into its last plane. Only
// those 5 of the 19 populations cross a plane, and each received slot has no other writer in
// the receiving block (its kernel writes that slot only from its own halo, which it never
// visits). Axes are exchanged one after the other, x then y, and the x planes carry the y halo
// rows with them: a population crossing an edge (c_x, c_y both nonzero) first goes to the x
// neighbour's y halo, and from there on to the diagonal block in the y exchange.
//
// The exchange runs after the kernel and before bounce-back: a received slot whose source
// node is solid carries a stale value, and the bounce-back of the receiving block overwrites
// exactly those slots. Only interior z (0 .. nz - 1) is sent: the kernel has already closed
// periodic z inside every row, halo rows included.

#include "lb/lattice_block.hpp"
#include "parallel/cartesian_decomposition.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace cortexflow::lb {

class HaloExchange {
public:
  HaloExchange(const LatticeBlock& block, const parallel::CartesianDecomposition& decomposition);

  /// True when this rank has no neighbour block (one rank, or no split axis).
  [[nodiscard]] bool empty() const { return axes_.empty(); }
  /// Exchanges the halo of `populations` (slot = i * padded_count + node) with the neighbour
  /// blocks; collective over the ranks of the decomposition.
  template <class T> void exchange(T* populations);

private:
  /// One side of one split axis: the slots sent (from this block's halo plane) and received
  /// (into its edge plane), as starting slots of rows of nz contiguous values.
  struct Side {
    int neighbour = -1;
    int tag = 0;
    std::vector<Index> send_rows;
    std::vector<Index> receive_rows;
  };
  struct Axis {
    std::array<Side, 2> sides;
  };
  std::vector<Axis> axes_;
  int nz_ = 0;
  std::vector<unsigned char> send_buffer_;
  std::vector<unsigned char> receive_buffer_;
};

} // namespace cortexflow::lb
