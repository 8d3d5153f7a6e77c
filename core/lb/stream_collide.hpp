#pragma once
// The fused collide-and-push-stream kernel over the fluid runs of a lattice block.
//
// For every fluid node: moments rho, j; equilibrium velocity u = (j + F/2) / rho (Guo, Zheng
// & Shi, PRE 65, 046308 (2002)); TRT collision with the Guo source term split into its even
// and odd parts, each relaxed with (1 - omega/2) of its own rate (Krueger et al. 2017, eq.
// 10.56 generalised to TRT as in Seta et al. / Ginzburg 2008):
//   f*_i = f_i - w+ (f+_i - e+_i) - w- (f-_i - e-_i) + (1 - w+/2) S+_i + (1 - w-/2) S-_i
//   e+_i = w_i rho (1 + 9/2 (c_i.u)^2 - 3/2 u^2),   e-_i = w_i rho 3 c_i.u,
//   S+_i = w_i (9 (c_i.u)(c_i.F) - 3 u.F),         S-_i = w_i 3 c_i.F,
// then f*_i is written to the neighbour x + c_i (push). The loop over a run is split in two
// contiguous passes: moments first, then one pass per opposite pair of directions, so every
// inner loop is a plain vectorizable loop over z; the second pass reads the row again from
// cache, not from memory.
//
// The forcing mode is a template parameter: with no force the Guo terms are not compiled in;
// a per-node force field adds three more read streams only when it is switched on.

#include "lb/collision.hpp"
#include "lb/d3q19.hpp"
#include "lb/lattice_block.hpp"
#include "lb/streaming_plan.hpp"

#include <array>
#include <utility>
#include <vector>

namespace cortexflow::lb {

enum class ForcingMode { none, uniform, field };

/// Force acting on the fluid, in lattice units (momentum per node and step).
template <class T> struct ForceInput {
  std::array<T, 3> uniform{};
  const T* field_x = nullptr; ///< per padded node, used in ForcingMode::field
  const T* field_y = nullptr;
  const T* field_z = nullptr;
};

namespace detail {

/// Per-thread scratch for one row of moments.
template <class T> struct RowScratch {
  std::vector<T> rho, ux, uy, uz, usq, fx, fy, fz;
  void resize(std::size_t n) {
    for (auto* v : {&rho, &ux, &uy, &uz, &usq, &fx, &fy, &fz}) {
      v->resize(n);
    }
  }
};

template <class T, ForcingMode mode, int pair>
inline void collide_pair(const T* __restrict src, T* __restrict dst, Index count,
                         const LatticeBlock& block, Index base, int z0, int z1,
                         const RowScratch<T>& s, T omega_even, T omega_odd) {
  constexpr int i = 2 * pair + 1;
  constexpr int o = i + 1;
  constexpr T cx = d3q19::c[i][0];
  constexpr T cy = d3q19::c[i][1];
  constexpr T cz = d3q19::c[i][2];
  constexpr T wi = d3q19::w[i];
  const T* __restrict fi_in = src + i * count + base;
  const T* __restrict fo_in = src + o * count + base;
  T* __restrict fi_out = dst + i * count + base + block.neighbour_offset(i);
  T* __restrict fo_out = dst + o * count + base + block.neighbour_offset(o);
  const T* __restrict rho = s.rho.data();
  const T* __restrict ux = s.ux.data();
  const T* __restrict uy = s.uy.data();
  const T* __restrict uz = s.uz.data();
  const T* __restrict usq = s.usq.data();
  const T* __restrict fx = s.fx.data();
  const T* __restrict fy = s.fy.data();
  const T* __restrict fz = s.fz.data();
  const T source_even = T(1) - T(0.5) * omega_even;
  const T source_odd = T(1) - T(0.5) * omega_odd;
#pragma omp simd
  for (int z = z0; z < z1; ++z) {
    const T fi = fi_in[z];
    const T fo = fo_in[z];
    const T cu = cx * ux[z] + cy * uy[z] + cz * uz[z];
    const T eq_even = wi * rho[z] * (T(1) + T(4.5) * cu * cu - T(1.5) * usq[z]);
    const T eq_odd = wi * rho[z] * T(3) * cu;
    T delta_even = -omega_even * (T(0.5) * (fi + fo) - eq_even);
    T delta_odd = -omega_odd * (T(0.5) * (fi - fo) - eq_odd);
    if constexpr (mode != ForcingMode::none) {
      const T cf = cx * fx[z] + cy * fy[z] + cz * fz[z];
      const T uf = ux[z] * fx[z] + uy[z] * fy[z] + uz[z] * fz[z];
      delta_even += source_even * wi * (T(9) * cu * cf - T(3) * uf);
      delta_odd += source_odd * wi * T(3) * cf;
    }
    fi_out[z] = fi + delta_even + delta_odd;
    fo_out[z] = fo + delta_even - delta_odd;
  }
}

template <class T, ForcingMode mode>
inline void stream_collide_run(const T* __restrict src, T* __restrict dst,
                               const LatticeBlock& block, Index base, int z0, int z1,
                               RowScratch<T>& s, const ForceInput<T>& force, T omega_even,
                               T omega_odd) {
  const Index count = block.padded_count();
  T* __restrict rho = s.rho.data();
  T* __restrict ux = s.ux.data();
  T* __restrict uy = s.uy.data();
  T* __restrict uz = s.uz.data();
  T* __restrict usq = s.usq.data();
  T* __restrict fx = s.fx.data();
  T* __restrict fy = s.fy.data();
  T* __restrict fz = s.fz.data();
  const T* __restrict f[d3q19::q];
  for (int i = 0; i < d3q19::q; ++i) {
    f[i] = src + i * count + base;
  }
  // Pass 1: moments. Momentum components written out per direction sign (D3Q19 table).
#pragma omp simd
  for (int z = z0; z < z1; ++z) {
    const T f0 = f[0][z], f1 = f[1][z], f2 = f[2][z], f3 = f[3][z], f4 = f[4][z];
    const T f5 = f[5][z], f6 = f[6][z], f7 = f[7][z], f8 = f[8][z], f9 = f[9][z];
    const T f10 = f[10][z], f11 = f[11][z], f12 = f[12][z], f13 = f[13][z], f14 = f[14][z];
    const T f15 = f[15][z], f16 = f[16][z], f17 = f[17][z], f18 = f[18][z];
    const T density = f0 + f1 + f2 + f3 + f4 + f5 + f6 + f7 + f8 + f9 + f10 + f11 + f12 + f13 +
                      f14 + f15 + f16 + f17 + f18;
    T jx = (f1 - f2) + (f7 - f8) + (f9 - f10) + (f11 - f12) + (f13 - f14);
    T jy = (f3 - f4) + (f7 - f8) - (f9 - f10) + (f15 - f16) + (f17 - f18);
    T jz = (f5 - f6) + (f11 - f12) - (f13 - f14) + (f15 - f16) - (f17 - f18);
    if constexpr (mode == ForcingMode::uniform) {
      fx[z] = force.uniform[0];
      fy[z] = force.uniform[1];
      fz[z] = force.uniform[2];
    } else if constexpr (mode == ForcingMode::field) {
      fx[z] = force.uniform[0] + force.field_x[base + z];
      fy[z] = force.uniform[1] + force.field_y[base + z];
      fz[z] = force.uniform[2] + force.field_z[base + z];
    }
    if constexpr (mode != ForcingMode::none) {
      jx += T(0.5) * fx[z];
      jy += T(0.5) * fy[z];
      jz += T(0.5) * fz[z];
    }
    const T inverse_density = T(1) / density;
    rho[z] = density;
    ux[z] = jx * inverse_density;
    uy[z] = jy * inverse_density;
    uz[z] = jz * inverse_density;
    usq[z] = ux[z] * ux[z] + uy[z] * uy[z] + uz[z] * uz[z];
  }
  // Pass 2a: rest population (even only; its Guo source is -3 w_0 u.F times (1 - w+/2)).
  {
    const T* __restrict f0_in = f[0];
    T* __restrict f0_out = dst + base;
    const T source_even = T(1) - T(0.5) * omega_even;
#pragma omp simd
    for (int z = z0; z < z1; ++z) {
      const T eq = T(d3q19::w_rest) * rho[z] * (T(1) - T(1.5) * usq[z]);
      T value = f0_in[z] - omega_even * (f0_in[z] - eq);
      if constexpr (mode != ForcingMode::none) {
        const T uf = ux[z] * fx[z] + uy[z] * fy[z] + uz[z] * fz[z];
        value -= source_even * T(d3q19::w_rest) * T(3) * uf;
      }
      f0_out[z] = value;
    }
  }
  // Pass 2b: the nine opposite pairs, each direction known at compile time.
  [&]<int... pair>(std::integer_sequence<int, pair...>) {
    (collide_pair<T, mode, pair>(src, dst, count, block, base, z0, z1, s, omega_even, omega_odd),
     ...);
  }(std::make_integer_sequence<int, 9>{});
}

} // namespace detail

/// One fused collide-and-stream step from `src` into `dst` over all fluid runs.
template <class T, ForcingMode mode>
void stream_collide(const LatticeBlock& block, const FluidRuns& runs, const T* src, T* dst,
                    const RelaxationRates& rates, const ForceInput<T>& force) {
  const int ny = block.interior()[1];
  const Index rows = static_cast<Index>(block.interior()[0]) * ny;
  const auto omega_even = static_cast<T>(rates.omega_even);
  const auto omega_odd = static_cast<T>(rates.omega_odd);
  const int halo = block.halo();
#pragma omp parallel
  {
    detail::RowScratch<T> scratch;
    scratch.resize(static_cast<std::size_t>(block.padded()[2]));
#pragma omp for schedule(static)
    for (Index row = 0; row < rows; ++row) {
      const int x = static_cast<int>(row / ny);
      const int y = static_cast<int>(row % ny);
      // base is the index of (x, y, z = -halo) so that z + halo addresses the row directly;
      // scratch arrays are indexed the same way.
      const Index base = block.index(x, y, -halo);
      for (Index r = runs.row_begin[static_cast<std::size_t>(row)];
           r < runs.row_begin[static_cast<std::size_t>(row) + 1]; ++r) {
        const int z0 = runs.z_begin[static_cast<std::size_t>(r)] + halo;
        const int z1 = runs.z_end[static_cast<std::size_t>(r)] + halo;
        detail::stream_collide_run<T, mode>(src, dst, block, base, z0, z1, scratch, force,
                                            omega_even, omega_odd);
      }
    }
  }
}

} // namespace cortexflow::lb
