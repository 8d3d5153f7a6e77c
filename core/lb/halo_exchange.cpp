#include "lb/halo_exchange.hpp"

#include "lb/d3q19.hpp"
#include "parallel/traffic.hpp"

#include <mpi.h>

#include <cstring>

namespace cortexflow::lb {

HaloExchange::HaloExchange(const LatticeBlock& block,
                           const parallel::CartesianDecomposition& decomposition)
    : nz_(block.interior()[2]) {
  const auto& n = block.interior();
  const Index count = block.padded_count();
  for (int axis = 0; axis < 2; ++axis) {
    const auto a = static_cast<std::size_t>(axis);
    if (!decomposition.split(axis)) {
      continue;
    }
    Axis exchange;
    for (int side = 0; side < 2; ++side) {
      Side& s = exchange.sides[static_cast<std::size_t>(side)];
      s.neighbour = decomposition.neighbours[a][static_cast<std::size_t>(side)];
      s.tag = 2 * axis + side;
      // Towards side 1 (above) go the populations with c_a = +1 from the halo plane n_a; they
      // arrive from the neighbour below into plane 0. Towards side 0 the mirror image.
      const int sign = side == 1 ? 1 : -1;
      const int send_plane = side == 1 ? n[a] : -1;
      const int receive_plane = side == 1 ? 0 : n[a] - 1;
      for (int i = 1; i < d3q19::q; ++i) {
        if (d3q19::c[static_cast<std::size_t>(i)][a] != sign) {
          continue;
        }
        // The x planes carry the y halo rows (edge populations); the y planes need interior x
        // only, the x halo having been exchanged before.
        const int from = axis == 0 ? -1 : 0;
        const int to = axis == 0 ? n[1] + 1 : n[0];
        for (int t = from; t < to; ++t) {
          const int x_send = axis == 0 ? send_plane : t;
          const int y_send = axis == 0 ? t : send_plane;
          const int x_receive = axis == 0 ? receive_plane : t;
          const int y_receive = axis == 0 ? t : receive_plane;
          s.send_rows.push_back(i * count + block.index(x_send, y_send, 0));
          s.receive_rows.push_back(i * count + block.index(x_receive, y_receive, 0));
        }
      }
    }
    axes_.push_back(std::move(exchange));
  }
}

template <class T> void HaloExchange::exchange(T* populations) {
  const auto row_bytes = static_cast<std::size_t>(nz_) * sizeof(T);
  for (const auto& axis : axes_) {
    // Tag k carries what moves towards side k: sent to the neighbour on side k, received from
    // the neighbour on the other side (the same rank for two blocks on a periodic axis).
    std::array<std::size_t, 2> bytes{};
    for (std::size_t k = 0; k < 2; ++k) {
      bytes[k] = axis.sides[k].send_rows.size() * row_bytes;
    }
    send_buffer_.resize(bytes[0] + bytes[1]);
    receive_buffer_.resize(bytes[0] + bytes[1]);
    std::array<MPI_Request, 4> requests{MPI_REQUEST_NULL, MPI_REQUEST_NULL, MPI_REQUEST_NULL,
                                        MPI_REQUEST_NULL};
    for (std::size_t k = 0; k < 2; ++k) {
      const Side& side = axis.sides[k];
      const int source = axis.sides[1 - k].neighbour;
      const std::size_t position = k == 0 ? 0 : bytes[0];
      if (source >= 0) {
        MPI_Irecv(receive_buffer_.data() + position, static_cast<int>(bytes[k]), MPI_BYTE, source,
                  side.tag, MPI_COMM_WORLD, &requests[2 * k]);
      }
      if (side.neighbour >= 0) {
        unsigned char* out = send_buffer_.data() + position;
        for (std::size_t r = 0; r < side.send_rows.size(); ++r) {
          std::memcpy(out + r * row_bytes, populations + side.send_rows[r], row_bytes);
        }
        ++parallel::traffic().halo_messages;
        parallel::traffic().halo_bytes += static_cast<std::int64_t>(bytes[k]);
        MPI_Isend(out, static_cast<int>(bytes[k]), MPI_BYTE, side.neighbour, side.tag,
                  MPI_COMM_WORLD, &requests[2 * k + 1]);
      }
    }
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    for (std::size_t k = 0; k < 2; ++k) {
      const Side& side = axis.sides[k];
      if (axis.sides[1 - k].neighbour < 0) {
        continue;
      }
      const unsigned char* in = receive_buffer_.data() + (k == 0 ? 0 : bytes[0]);
      for (std::size_t r = 0; r < side.receive_rows.size(); ++r) {
        std::memcpy(populations + side.receive_rows[r], in + r * row_bytes, row_bytes);
      }
    }
  }
}

template void HaloExchange::exchange<double>(double* populations);
template void HaloExchange::exchange<float>(float* populations);

} // namespace cortexflow::lb
