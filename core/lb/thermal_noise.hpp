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

namespace cortexflow::lb {

/// Noise numbers per node: 15 non-conserved modes, drawn as four blocks of four.
inline constexpr int noise_per_node = 16;

struct ThermalInput {
  std::uint64_t seed = 0;
  std::uint64_t step = 0;
  /// sqrt(mu b_k (1 - gamma_k^2)) per mode (0 for the conserved ones); times sqrt(rho).
  std::array<double, mrt::modes> amplitude{};
};

/// Fills noise[j * stride + z], j < 16, for the nodes z0 <= z < z1 of the row whose node z = 0
/// has the global index `row_start`.
template <class T>
inline void fill_row_noise(T* __restrict noise, int stride, std::int64_t row_start, int z0, int z1,
                           const ThermalInput& thermal) {
  const auto k0 = static_cast<std::uint32_t>(thermal.seed);
  const auto k1 = static_cast<std::uint32_t>(thermal.seed >> 32U);
  const auto step = static_cast<std::uint32_t>(thermal.step);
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
