#include "parallel/exchange.hpp"

#include "parallel/communicator.hpp"
#include "parallel/reductions.hpp"
#include "parallel/traffic.hpp"

#include <mpi.h>

#include <stdexcept>

namespace cortexflow::parallel {

std::vector<std::vector<double>> exchange(const std::vector<std::vector<double>>& send) {
  const int ranks = world_size();
  if (static_cast<int>(send.size()) != ranks) {
    throw std::logic_error("parallel::exchange: one send buffer per rank expected");
  }
  if (ranks == 1) {
    return send;
  }
  std::vector<int> send_counts(static_cast<std::size_t>(ranks));
  std::vector<int> send_offsets(static_cast<std::size_t>(ranks));
  std::vector<double> send_flat;
  for (std::size_t r = 0; r < send.size(); ++r) {
    send_counts[r] = static_cast<int>(send[r].size());
    send_offsets[r] = static_cast<int>(send_flat.size());
    send_flat.insert(send_flat.end(), send[r].begin(), send[r].end());
  }
  std::vector<int> receive_counts(static_cast<std::size_t>(ranks));
  auto& sent = traffic();
  ++sent.exchange_calls;
  for (std::size_t r = 0; r < send.size(); ++r) {
    if (static_cast<int>(r) != world_rank()) {
      sent.exchange_bytes +=
          static_cast<std::int64_t>(send[r].size() * sizeof(double) + sizeof(int));
    }
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> receive_offsets(static_cast<std::size_t>(ranks));
  int total = 0;
  for (std::size_t r = 0; r < receive_counts.size(); ++r) {
    receive_offsets[r] = total;
    total += receive_counts[r];
  }
  std::vector<double> receive_flat(static_cast<std::size_t>(total));
  MPI_Alltoallv(send_flat.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE,
                receive_flat.data(), receive_counts.data(), receive_offsets.data(), MPI_DOUBLE,
                MPI_COMM_WORLD);
  std::vector<std::vector<double>> received(static_cast<std::size_t>(ranks));
  for (std::size_t r = 0; r < received.size(); ++r) {
    const auto begin = receive_flat.begin() + receive_offsets[r];
    received[r].assign(begin, begin + receive_counts[r]);
  }
  return received;
}

std::vector<std::vector<double>> exchange_with(const std::vector<int>& partners,
                                               const std::vector<std::vector<double>>& send) {
  if (send.size() != partners.size()) {
    throw std::logic_error("parallel::exchange_with: one send buffer per partner expected");
  }
  std::vector<std::vector<double>> received(partners.size());
  if (partners.empty()) {
    return received;
  }
  // The counts first (their own tag), then the values, each with non-blocking sends and
  // receives so that no order of the partners can deadlock.
  constexpr int count_tag = 7301;
  constexpr int values_tag = 7302;
  const auto n = partners.size();
  std::vector<std::int64_t> send_counts(n);
  std::vector<std::int64_t> receive_counts(n);
  std::vector<MPI_Request> requests;
  requests.reserve(2 * n);
  auto& sent = traffic();
  for (std::size_t k = 0; k < n; ++k) {
    send_counts[k] = static_cast<std::int64_t>(send[k].size());
    requests.emplace_back();
    MPI_Irecv(&receive_counts[k], 1, MPI_INT64_T, partners[k], count_tag, MPI_COMM_WORLD,
              &requests.back());
    requests.emplace_back();
    MPI_Isend(&send_counts[k], 1, MPI_INT64_T, partners[k], count_tag, MPI_COMM_WORLD,
              &requests.back());
    ++sent.neighbour_messages;
    sent.neighbour_bytes += static_cast<std::int64_t>(sizeof(std::int64_t));
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  requests.clear();
  for (std::size_t k = 0; k < n; ++k) {
    received[k].resize(static_cast<std::size_t>(receive_counts[k]));
    if (receive_counts[k] > 0) {
      requests.emplace_back();
      MPI_Irecv(received[k].data(), static_cast<int>(receive_counts[k]), MPI_DOUBLE, partners[k],
                values_tag, MPI_COMM_WORLD, &requests.back());
    }
    if (send_counts[k] > 0) {
      requests.emplace_back();
      MPI_Isend(send[k].data(), static_cast<int>(send_counts[k]), MPI_DOUBLE, partners[k],
                values_tag, MPI_COMM_WORLD, &requests.back());
      ++sent.neighbour_messages;
      sent.neighbour_bytes += send_counts[k] * static_cast<std::int64_t>(sizeof(double));
    }
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  return received;
}

void broadcast_from(std::vector<double>& values, int root) {
  if (world_size() == 1) {
    return;
  }
  auto length = static_cast<std::int64_t>(values.size());
  if (world_rank() == root) {
    ++traffic().broadcast_calls;
    traffic().broadcast_bytes += length * static_cast<std::int64_t>(sizeof(double));
  }
  MPI_Bcast(&length, 1, MPI_INT64_T, root, MPI_COMM_WORLD);
  values.resize(static_cast<std::size_t>(length));
  MPI_Bcast(values.data(), static_cast<int>(length), MPI_DOUBLE, root, MPI_COMM_WORLD);
}

void max_over_ranks_in_place(std::vector<std::int64_t>& values) {
  if (world_size() == 1 || values.empty()) {
    return;
  }
  ++traffic().reduce_calls;
  traffic().reduce_bytes += static_cast<std::int64_t>(values.size() * sizeof(std::int64_t));
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_MAX,
                MPI_COMM_WORLD);
}

bool agree_on_failure(std::string& message) {
  if (world_size() == 1) {
    return !message.empty();
  }
  const std::int64_t ranks = world_size();
  const std::int64_t failed = min_over_ranks(message.empty() ? ranks : world_rank());
  if (failed == ranks) {
    return false;
  }
  broadcast_from(message, static_cast<int>(failed));
  return true;
}

} // namespace cortexflow::parallel
