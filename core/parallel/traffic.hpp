#pragma once
// What this rank sends to the others, counted at the engine's few MPI calls (exchange.cpp,
// reductions.cpp, block_gather.cpp, lb/halo_exchange.cpp): the numbers behind the weak-scaling
// model of doc/parallel.md. Bytes are the payload this rank hands to MPI for other ranks:
// point-to-point and all-to-all sends as they are; a reduction or a broadcast as its payload
// once (what MPI's algorithm moves on top, about twice that for a large allreduce, depends on
// the library); an all-gather as its local part times the other ranks.

#include <cstdint>

namespace cortexflow::parallel {

struct Traffic {
  std::int64_t halo_bytes = 0;         ///< LB halo rows sent to neighbour blocks
  std::int64_t halo_messages = 0;      ///< their sends
  std::int64_t exchange_bytes = 0;     ///< all-to-all payloads for other ranks (IBM routing, cells)
  std::int64_t exchange_calls = 0;     ///< all-to-all exchanges
  std::int64_t neighbour_bytes = 0;    ///< point-to-point sends to neighbour blocks (cell boxes,
                                       ///< migrating cells), with their counts
  std::int64_t neighbour_messages = 0; ///< those sends
  std::int64_t reduce_bytes = 0;       ///< allreduce payloads
  std::int64_t reduce_calls = 0;       ///< allreduces
  std::int64_t broadcast_bytes = 0;    ///< broadcast payloads sent (by the root)
  std::int64_t broadcast_calls = 0;    ///< broadcasts
  std::int64_t gather_bytes = 0;       ///< all-gather parts sent to the other ranks
  std::int64_t gather_calls = 0;       ///< all-gathers
};

/// This rank's counts since the start or the last reset_traffic().
[[nodiscard]] Traffic& traffic();
void reset_traffic();

} // namespace cortexflow::parallel
