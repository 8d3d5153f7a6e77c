#pragma once
// Philox4x32-10 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as easy as 1, 2, 3",
// SC'11), written as plain 32/64-bit integer arithmetic so that a loop over nodes vectorizes
// (Random123's own implementation does not, measured: 7.8 ns per call). It produces the same
// numbers as Random123's r123::Philox4x32 (tested in test_random.cpp), so draws are keyed the
// same way everywhere: a pure function of (key, counter).

#include <array>
#include <cmath>
#include <cstdint>

namespace cortexflow {

struct PhiloxCounter {
  std::uint32_t c0, c1, c2, c3;
};

/// The four 32-bit outputs for `counter` and key (k0, k1), into r0..r3 (scalars, so that a
/// loop over nodes keeps them in vector registers).
[[gnu::always_inline]] inline void philox4x32_10(PhiloxCounter counter, std::uint32_t k0,
                                                 std::uint32_t k1, std::uint32_t& r0,
                                                 std::uint32_t& r1, std::uint32_t& r2,
                                                 std::uint32_t& r3) {
  constexpr std::uint64_t multiplier0 = 0xD2511F53U;
  constexpr std::uint64_t multiplier1 = 0xCD9E8D57U;
  constexpr std::uint32_t weyl0 = 0x9E3779B9U;
  constexpr std::uint32_t weyl1 = 0xBB67AE85U;
  std::uint32_t c0 = counter.c0;
  std::uint32_t c1 = counter.c1;
  std::uint32_t c2 = counter.c2;
  std::uint32_t c3 = counter.c3;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += weyl0;
      k1 += weyl1;
    }
    const std::uint64_t product0 = multiplier0 * c0;
    const std::uint64_t product1 = multiplier1 * c2;
    const auto hi0 = static_cast<std::uint32_t>(product0 >> 32U);
    const auto lo0 = static_cast<std::uint32_t>(product0);
    const auto hi1 = static_cast<std::uint32_t>(product1 >> 32U);
    const auto lo1 = static_cast<std::uint32_t>(product1);
    c0 = hi1 ^ c1 ^ k0;
    c1 = lo1;
    c2 = hi0 ^ c3 ^ k1;
    c3 = lo0;
  }
  r0 = c0;
  r1 = c1;
  r2 = c2;
  r3 = c3;
}

inline std::array<std::uint32_t, 4> philox4x32_10(PhiloxCounter counter, std::uint32_t k0,
                                                  std::uint32_t k1) {
  std::array<std::uint32_t, 4> r{};
  philox4x32_10(counter, k0, k1, r[0], r[1], r[2], r[3]);
  return r;
}

/// A 32-bit draw mapped to a uniform number of zero mean and unit variance,
/// sqrt(12) ((r + 1/2) / 2^32 - 1/2), as one fused multiply-add so that scalar and vector code
/// (thermal_noise.hpp) round identically.
inline constexpr double unit_variance_scale = 3.4641016151377544 / 4294967296.0; // sqrt(12)/2^32
inline constexpr double unit_variance_offset = 0.5 * unit_variance_scale - 1.7320508075688772;

template <class T> [[gnu::always_inline]] inline T unit_variance_uniform(std::uint32_t r) {
  return T(std::fma(static_cast<double>(r), unit_variance_scale, unit_variance_offset));
}

} // namespace cortexflow
