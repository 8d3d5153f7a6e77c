#pragma once
// Thermal fluctuations of the fluctuating LB (Adhikari et al., Europhys. Lett. 71, 473 (2005);
// Duenweg, Schiller & Ladd, PRE 76, 036704 (2007)): after relaxation every non-conserved mode
// k gets  sqrt(mu rho b_k (1 - gamma_k^2)) r_k  with mu = kT / c_s^2 (lattice units), so that
// the stationary variance of mode k is mu rho b_k: equipartition, <u_a^2> = kT / rho per node.
// The r_k have zero mean and unit variance (uniform: the collision mixes them, and only the
// variance enters the fluctuation-dissipation balance).
//
// Draws are keyed by (seed) and counted by (global node index, step, draw block): a pure
// function of them, so the noise does not depend on threads, ranks or visiting order.

#include "lb/mrt_basis.hpp"
#include "utils/philox.hpp"

#include <array>
#include <cstdint>
#include <type_traits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace cortexflow::lb {

/// Noise numbers per node: 15 non-conserved modes, drawn as four blocks of four.
inline constexpr int noise_per_node = 16;

struct ThermalInput {
  std::uint64_t seed = 0;
  std::uint64_t step = 0;
  /// sqrt(mu b_k (1 - gamma_k^2)) per mode (0 for the conserved ones); times sqrt(rho).
  std::array<double, mrt::modes> amplitude{};
};

#if defined(__AVX512F__)
namespace detail {

/// Philox4x32-10 on 8 counters at once, each 32-bit word in the low half of a 64-bit lane, so
/// that one 32x32 -> 64-bit multiply (vpmuludq) gives both halves of a Philox product without
/// shuffles, and one three-way xor (vpternlogq) forms each new word: 6 instructions per round
/// and 8 counters. The upper halves of the lanes carry garbage, which neither the multiplies
/// (they read the low halves) nor the final conversion (it truncates) look at.
[[gnu::always_inline]] inline void philox_8_lanes(__m512i& c0, __m512i& c1, __m512i& c2,
                                                  __m512i& c3, std::uint32_t k0, std::uint32_t k1) {
  // The maskz forms with all lanes set avoid the "undefined" pass-through operands of the plain
  // intrinsics, which GCC 12 reports as maybe-uninitialized.
  constexpr __mmask8 all = 0xFF;
  constexpr int three_way_xor = 0x96;
  const __m512i multiplier0 = _mm512_set1_epi64(0xD2511F53);
  const __m512i multiplier1 = _mm512_set1_epi64(0xCD9E8D57);
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += 0x9E3779B9U;
      k1 += 0xBB67AE85U;
    }
    const __m512i product0 = _mm512_maskz_mul_epu32(all, c0, multiplier0);
    const __m512i product1 = _mm512_maskz_mul_epu32(all, c2, multiplier1);
    const __m512i key0 = _mm512_set1_epi64(static_cast<long long>(k0));
    const __m512i key1 = _mm512_set1_epi64(static_cast<long long>(k1));
    c0 = _mm512_maskz_ternarylogic_epi64(all, _mm512_maskz_srli_epi64(all, product1, 32), c1, key0,
                                         three_way_xor);
    c2 = _mm512_maskz_ternarylogic_epi64(all, _mm512_maskz_srli_epi64(all, product0, 32), c3, key1,
                                         three_way_xor);
    c1 = product1;
    c3 = product0;
  }
}

/// The low 32 bits of 8 lanes to unit-variance uniform doubles, stored at out[0..7].
[[gnu::always_inline]] inline void store_unit_variance(double* out, __m512i r) {
  constexpr __mmask8 all = 0xFF;
  const __m512d scale = _mm512_set1_pd(unit_variance_scale);
  const __m512d offset = _mm512_set1_pd(unit_variance_offset);
  const __m512d value = _mm512_maskz_cvtepu32_pd(all, _mm512_maskz_cvtepi64_epi32(all, r));
  _mm512_storeu_pd(out, _mm512_fmadd_pd(value, scale, offset));
}

} // namespace detail
#endif

/// Fills noise[j * stride + z], j < 16, for the nodes z0 <= z < z1 of the row whose node z = 0
/// has the global index `row_start`.
template <class T>
inline void fill_row_noise(T* __restrict noise, int stride, std::int64_t row_start, int z0, int z1,
                           const ThermalInput& thermal) {
  const auto k0 = static_cast<std::uint32_t>(thermal.seed);
  const auto k1 = static_cast<std::uint32_t>(thermal.seed >> 32U);
  const auto step = static_cast<std::uint32_t>(thermal.step);
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<T, double>) {
    const __m512i lanes = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
    for (; z0 + 8 <= z1; z0 += 8) {
      const auto first = static_cast<std::uint64_t>(row_start + z0);
      if ((first >> 32U) != ((first + 7) >> 32U)) {
        break; // the 8 counters straddle 2^32: the portable loop below handles the rest
      }
      // The four draw blocks of these 8 nodes are independent chains: unrolled, their rounds
      // interleave and hide the multiply latency.
#pragma GCC unroll 4
      for (std::uint32_t block = 0; block < 4; ++block) {
        __m512i c0 =
            _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(first & 0xFFFFFFFFU)), lanes);
        __m512i c1 = _mm512_set1_epi64(static_cast<long long>(first >> 32U));
        __m512i c2 = _mm512_set1_epi64(static_cast<long long>(step));
        __m512i c3 = _mm512_set1_epi64(static_cast<long long>(block));
        detail::philox_8_lanes(c0, c1, c2, c3, k0, k1);
        T* out = noise + 4 * block * static_cast<std::uint32_t>(stride) + z0;
        detail::store_unit_variance(out, c0);
        detail::store_unit_variance(out + stride, c1);
        detail::store_unit_variance(out + 2 * stride, c2);
        detail::store_unit_variance(out + 3 * stride, c3);
      }
    }
  }
#endif
  for (std::uint32_t block = 0; block < 4; ++block) {
    T* __restrict out = noise + 4 * block * static_cast<std::uint32_t>(stride);
#pragma omp simd
    for (int z = z0; z < z1; ++z) {
      const auto node = static_cast<std::uint64_t>(row_start + z);
      std::uint32_t r0 = 0;
      std::uint32_t r1 = 0;
      std::uint32_t r2 = 0;
      std::uint32_t r3 = 0;
      philox4x32_10(
          {static_cast<std::uint32_t>(node), static_cast<std::uint32_t>(node >> 32U), step, block},
          k0, k1, r0, r1, r2, r3);
      out[z] = unit_variance_uniform<T>(r0);
      out[stride + z] = unit_variance_uniform<T>(r1);
      out[2 * stride + z] = unit_variance_uniform<T>(r2);
      out[3 * stride + z] = unit_variance_uniform<T>(r3);
    }
  }
}

} // namespace cortexflow::lb
