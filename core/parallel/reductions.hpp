#pragma once
// Collective reductions over all ranks (MPI_COMM_WORLD). On a single process without MPI they
// return their argument, so callers need no special case. Every rank gets the result.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cortexflow::parallel {

[[nodiscard]] double sum_over_ranks(double value);
[[nodiscard]] std::int64_t sum_over_ranks(std::int64_t value);
[[nodiscard]] std::array<double, 3> sum_over_ranks(const std::array<double, 3>& value);
[[nodiscard]] double max_over_ranks(double value);
[[nodiscard]] std::int64_t min_over_ranks(std::int64_t value);
/// Element-wise sum over the ranks, in place.
void sum_over_ranks_in_place(std::vector<double>& values);
/// `text` of rank `root` on every rank.
void broadcast_from(std::string& text, int root);

} // namespace cortexflow::parallel
