#include "parallel/reductions.hpp"

#include "parallel/communicator.hpp"
#include "parallel/traffic.hpp"

#include <mpi.h>

namespace cortexflow::parallel {

namespace {

void count_reduction(std::size_t bytes) {
  ++traffic().reduce_calls;
  traffic().reduce_bytes += static_cast<std::int64_t>(bytes);
}

template <class T> T reduce(T value, MPI_Datatype type, MPI_Op op) {
  if (world_size() == 1) {
    return value;
  }
  count_reduction(sizeof(T));
  T result{};
  MPI_Allreduce(&value, &result, 1, type, op, MPI_COMM_WORLD);
  return result;
}

} // namespace

double sum_over_ranks(double value) {
  return reduce(value, MPI_DOUBLE, MPI_SUM);
}

std::int64_t sum_over_ranks(std::int64_t value) {
  return reduce(value, MPI_INT64_T, MPI_SUM);
}

std::array<double, 3> sum_over_ranks(const std::array<double, 3>& value) {
  if (world_size() == 1) {
    return value;
  }
  std::array<double, 3> result{};
  count_reduction(sizeof(result));
  MPI_Allreduce(value.data(), result.data(), 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return result;
}

double max_over_ranks(double value) {
  return reduce(value, MPI_DOUBLE, MPI_MAX);
}

std::int64_t min_over_ranks(std::int64_t value) {
  return reduce(value, MPI_INT64_T, MPI_MIN);
}

void sum_over_ranks_in_place(std::vector<double>& values) {
  if (world_size() == 1 || values.empty()) {
    return;
  }
  count_reduction(values.size() * sizeof(double));
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM,
                MPI_COMM_WORLD);
}

void broadcast_from(std::string& text, int root) {
  if (world_size() == 1) {
    return;
  }
  auto length = static_cast<std::int64_t>(text.size());
  if (world_rank() == root) {
    ++traffic().broadcast_calls;
    traffic().broadcast_bytes += length;
  }
  MPI_Bcast(&length, 1, MPI_INT64_T, root, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), static_cast<int>(length), MPI_CHAR, root, MPI_COMM_WORLD);
}

} // namespace cortexflow::parallel
