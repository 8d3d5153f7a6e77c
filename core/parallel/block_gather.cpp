#include "parallel/block_gather.hpp"

#include "parallel/communicator.hpp"
#include "parallel/traffic.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdint>

namespace cortexflow::parallel {

namespace {

template <class T> MPI_Datatype mpi_type();
template <> MPI_Datatype mpi_type<double>() {
  return MPI_DOUBLE;
}
template <> MPI_Datatype mpi_type<std::uint8_t>() {
  return MPI_UINT8_T;
}

template <class T>
std::vector<T> gather(const std::vector<T>& local, const CartesianDecomposition& d,
                      int components) {
  const int ranks = d.rank_count();
  if (ranks == 1) {
    return local;
  }
  std::vector<int> counts(static_cast<std::size_t>(ranks));
  std::vector<int> displacements(static_cast<std::size_t>(ranks));
  int total = 0;
  for (int r = 0; r < ranks; ++r) {
    const auto e = d.extent_of(d.coords_of(r));
    counts[static_cast<std::size_t>(r)] = e[0] * e[1] * e[2] * components;
    displacements[static_cast<std::size_t>(r)] = total;
    total += counts[static_cast<std::size_t>(r)];
  }
  std::vector<T> blocks(static_cast<std::size_t>(total));
  ++traffic().gather_calls;
  traffic().gather_bytes += static_cast<std::int64_t>(local.size() * sizeof(T)) * (ranks - 1);
  MPI_Allgatherv(local.data(), static_cast<int>(local.size()), mpi_type<T>(), blocks.data(),
                 counts.data(), displacements.data(), mpi_type<T>(), MPI_COMM_WORLD);
  const auto& n = d.global_shape;
  std::vector<T> global(blocks.size());
  for (int r = 0; r < ranks; ++r) {
    const auto c = d.coords_of(r);
    const auto o = d.offset_of(c);
    const auto e = d.extent_of(c);
    // z is never split: each (x, y) row of a block is one contiguous run of the global array.
    const auto row = static_cast<std::ptrdiff_t>(n[2]) * components;
    const T* source = blocks.data() + displacements[static_cast<std::size_t>(r)];
    for (int x = 0; x < e[0]; ++x) {
      for (int y = 0; y < e[1]; ++y) {
        const std::ptrdiff_t target =
            (static_cast<std::ptrdiff_t>(o[0] + x) * n[1] + (o[1] + y)) * row;
        std::copy_n(source, row, global.begin() + target);
        source += row;
      }
    }
  }
  return global;
}

} // namespace

std::vector<double> gather_blocks(const std::vector<double>& local,
                                  const CartesianDecomposition& decomposition, int components) {
  return gather(local, decomposition, components);
}

std::vector<std::uint8_t> gather_blocks(const std::vector<std::uint8_t>& local,
                                        const CartesianDecomposition& decomposition,
                                        int components) {
  return gather(local, decomposition, components);
}

} // namespace cortexflow::parallel
