#pragma once
// Gathers a field stored per block of the Cartesian decomposition into the global C-order
// array on every rank (what NumPy sees: shape (nx, ny, nz[, components])). Blocks split
// along y are not contiguous in global C order, so the gathered blocks are placed row by row.

#include "parallel/cartesian_decomposition.hpp"

#include <cstdint>
#include <vector>

namespace cortexflow::parallel {

/// `local` holds this rank's block in C order over its extent, `components` values per node.
[[nodiscard]] std::vector<double> gather_blocks(const std::vector<double>& local,
                                                const CartesianDecomposition& decomposition,
                                                int components);
[[nodiscard]] std::vector<std::uint8_t> gather_blocks(const std::vector<std::uint8_t>& local,
                                                      const CartesianDecomposition& decomposition,
                                                      int components);

} // namespace cortexflow::parallel
