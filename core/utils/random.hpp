#pragma once
// Counter-based random numbers (Random123 Philox4x32-10, Salmon et al., SC'11). A draw is a
// pure function of (seed, stream keys, counter), so results do not depend on the number of
// threads or ranks or on the order in which nodes are visited (DESIGN.md section 5).

#include <Random123/philox.h>

#include <array>
#include <cstdint>

namespace cortexflow {

/// Four uniform numbers in (0, 1) for the key (seed, key) and the counter (c0, c1, c2, c3).
inline std::array<double, 4> philox_uniform4(std::uint64_t seed, std::uint32_t key,
                                             std::uint32_t c0, std::uint32_t c1, std::uint32_t c2,
                                             std::uint32_t c3) {
  using Generator = r123::Philox4x32;
  const Generator::key_type k = {
      {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32U) ^ key}};
  const Generator::ctr_type c = {{c0, c1, c2, c3}};
  const Generator::ctr_type r = Generator()(c, k);
  std::array<double, 4> out{};
  // Map 32-bit integers to the open interval (0, 1): (r + 1/2) / 2^32.
  constexpr double scale = 1.0 / 4294967296.0;
  for (int i = 0; i < 4; ++i) {
    out[static_cast<std::size_t>(i)] =
        (static_cast<double>(r[static_cast<std::size_t>(i)]) + 0.5) * scale;
  }
  return out;
}

} // namespace cortexflow
