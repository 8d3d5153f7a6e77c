#include "lb/lattice_block.hpp"

#include "utils/errors.hpp"

namespace cortexflow::lb {

LatticeBlock::LatticeBlock(const std::array<int, 3>& interior, int halo,
                           const std::array<int, 3>& offset, const std::array<int, 3>& global_shape,
                           int value_size)
    : interior_(interior), offset_(offset), global_shape_(global_shape), halo_(halo) {
  if (value_size != 4 && value_size != 8) {
    throw_parameter_error("LatticeBlock", "value_size", value_size, "4 (float) or 8 (double)");
  }
  const int alignment_nodes = alignment_bytes / value_size;
  if (halo_ < 1) {
    throw_parameter_error("LatticeBlock", "halo", halo_, "an integer >= 1");
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (interior_[axis] < 1) {
      throw_parameter_error("LatticeBlock", "interior[" + std::to_string(axis) + "]",
                            interior_[axis], "an integer >= 1");
    }
    padded_[axis] = interior_[axis] + 2 * halo_;
    if (global_shape_[axis] == 0) {
      global_shape_[axis] = interior_[axis];
    }
    if (offset_[axis] < 0 || offset_[axis] + interior_[axis] > global_shape_[axis]) {
      throw_parameter_error("LatticeBlock", "offset[" + std::to_string(axis) + "]", offset_[axis],
                            "a block inside the global lattice");
    }
  }
  z_front_ = (halo_ + alignment_nodes - 1) / alignment_nodes * alignment_nodes;
  padded_[2] =
      (z_front_ + interior_[2] + halo_ + alignment_nodes - 1) / alignment_nodes * alignment_nodes;
  padded_count_ = Index{padded_[0]} * padded_[1] * padded_[2];
}

} // namespace cortexflow::lb
