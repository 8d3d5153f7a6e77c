#pragma once
// The fused collide-and-push-stream kernel over the fluid runs of a lattice block.
//
// For every fluid node: moments rho, j; equilibrium velocity u = (j + F/2) / rho (Guo, Zheng
// & Shi, PRE 65, 046308 (2002)); TRT collision with the Guo source term split into its even
// and odd parts, each relaxed with (1 - omega/2) of its own rate (Krueger et al. 2017, eq.
// 6.14 and sec. 10.7.2):
//   f*_i = f_i - w+ (f+_i - e+_i) - w- (f-_i - e-_i) + (1 - w+/2) S+_i + (1 - w-/2) S-_i
//   e+_i = w_i (rho (1 - 3/2 u^2) + 9/2 (c_i.j)(c_i.u)),   e-_i = 3 w_i c_i.j,   j = rho u,
//   S+_i = w_i (9 (c_i.u)(c_i.F) - 3 u.F),                 S-_i = 3 w_i c_i.F,
// then f*_i is written to the neighbour x + c_i (push). The work on a run of fluid nodes is
// split into contiguous passes: moments first (one pass reading the 19 populations), then one
// pass per opposite pair of directions, which re-reads its two populations from cache. Every
// inner loop is a plain vectorizable loop over z, and every lattice direction is a
// compile-time constant, so products with zero velocity components do not exist in the code.
//
// The forcing mode is a template parameter: with no force the Guo terms are not compiled in; a
// per-node force field adds three read streams only when it is switched on. With
// `nontemporal`, results go to memory with streaming stores (for lattices far larger than the
// caches; see utils/streaming_store.hpp).

#include "lb/collision.hpp"
#include "lb/d3q19.hpp"
#include "lb/lattice_block.hpp"
#include "lb/streaming_plan.hpp"
#include "utils/aligned_allocator.hpp"
#include "utils/streaming_store.hpp"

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

/// Per-thread scratch for one row: moments from pass 1 and the two output rows of a pair.
template <class T> struct RowScratch {
  AlignedVector<T> rest_term, ux, uy, uz, jx, jy, jz, fx, fy, fz, uf, out_a, out_b;
  void resize(std::size_t n) {
    for (auto* v : {&rest_term, &ux, &uy, &uz, &jx, &jy, &jz, &fx, &fy, &fz, &uf, &out_a, &out_b}) {
      v->resize(n);
    }
  }
};

/// c . v for a compile-time lattice direction (cx, cy, cz) in {-1, 0, 1}^3: only the nonzero
/// terms are formed.
template <int cx, int cy, int cz, class T> inline T lattice_dot(T vx, T vy, T vz) {
  T sum = T(0);
  bool first = true;
  auto add = [&](int c, T v) {
    if (c == 0) {
      return;
    }
    const T term = c > 0 ? v : -v;
    sum = first ? term : sum + term;
    first = false;
  };
  add(cx, vx);
  add(cy, vy);
  add(cz, vz);
  return sum;
}

template <class T, ForcingMode mode, bool nontemporal, int pair>
inline void collide_pair(const T* __restrict src, T* __restrict dst, Index count,
                         const LatticeBlock& block, Index base, int z0, int z1, RowScratch<T>& s,
                         T omega_even, T omega_odd) {
  constexpr int i = 2 * pair + 1;
  constexpr int o = i + 1;
  constexpr int cx = d3q19::c[i][0];
  constexpr int cy = d3q19::c[i][1];
  constexpr int cz = d3q19::c[i][2];
  constexpr T wi = d3q19::w[i];
  const T* __restrict fi_in = src + i * count + base;
  const T* __restrict fo_in = src + o * count + base;
  const T* __restrict rest_term = s.rest_term.data();
  const T* __restrict ux = s.ux.data();
  const T* __restrict uy = s.uy.data();
  const T* __restrict uz = s.uz.data();
  const T* __restrict jx = s.jx.data();
  const T* __restrict jy = s.jy.data();
  const T* __restrict jz = s.jz.data();
  const T* __restrict fx = s.fx.data();
  const T* __restrict fy = s.fy.data();
  const T* __restrict fz = s.fz.data();
  const T* __restrict uf = s.uf.data();
  // Plain stores go straight to the neighbours; streaming stores go through a row buffer so
  // that they can start at an aligned address.
  T* __restrict out_i =
      nontemporal ? s.out_a.data() : dst + i * count + base + block.neighbour_offset(i);
  T* __restrict out_o =
      nontemporal ? s.out_b.data() : dst + o * count + base + block.neighbour_offset(o);
  const T source_even = (T(1) - T(0.5) * omega_even) * wi;
  const T source_odd = (T(1) - T(0.5) * omega_odd) * T(3) * wi;
#pragma omp simd
  for (int z = z0; z < z1; ++z) {
    const T fi = fi_in[z];
    const T fo = fo_in[z];
    const T cu = lattice_dot<cx, cy, cz>(ux[z], uy[z], uz[z]);
    const T cj = lattice_dot<cx, cy, cz>(jx[z], jy[z], jz[z]);
    const T eq_even = wi * (rest_term[z] + T(4.5) * cj * cu);
    const T eq_odd = T(3) * wi * cj;
    T delta_even = -omega_even * (T(0.5) * (fi + fo) - eq_even);
    T delta_odd = -omega_odd * (T(0.5) * (fi - fo) - eq_odd);
    if constexpr (mode != ForcingMode::none) {
      const T cf = lattice_dot<cx, cy, cz>(fx[z], fy[z], fz[z]);
      delta_even += source_even * (T(9) * cu * cf - uf[z]);
      delta_odd += source_odd * cf;
    }
    out_i[z] = fi + delta_even + delta_odd;
    out_o[z] = fo + delta_even - delta_odd;
  }
  if constexpr (nontemporal) {
    store_row<true>(dst + i * count + base + block.neighbour_offset(i) + z0, out_i + z0, z1 - z0);
    store_row<true>(dst + o * count + base + block.neighbour_offset(o) + z0, out_o + z0, z1 - z0);
  }
}

template <class T, ForcingMode mode, bool nontemporal>
inline void stream_collide_run(const T* __restrict src, T* __restrict dst,
                               const LatticeBlock& block, Index base, int z0, int z1,
                               RowScratch<T>& s, const ForceInput<T>& force, T omega_even,
                               T omega_odd) {
  const Index count = block.padded_count();
  T* __restrict rest_term = s.rest_term.data();
  T* __restrict ux = s.ux.data();
  T* __restrict uy = s.uy.data();
  T* __restrict uz = s.uz.data();
  T* __restrict jx_out = s.jx.data();
  T* __restrict jy_out = s.jy.data();
  T* __restrict jz_out = s.jz.data();
  T* __restrict fx = s.fx.data();
  T* __restrict fy = s.fy.data();
  T* __restrict fz = s.fz.data();
  T* __restrict uf = s.uf.data();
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
    T force_x = T(0), force_y = T(0), force_z = T(0);
    if constexpr (mode == ForcingMode::uniform) {
      force_x = force.uniform[0];
      force_y = force.uniform[1];
      force_z = force.uniform[2];
    } else if constexpr (mode == ForcingMode::field) {
      force_x = force.uniform[0] + force.field_x[base + z];
      force_y = force.uniform[1] + force.field_y[base + z];
      force_z = force.uniform[2] + force.field_z[base + z];
    }
    if constexpr (mode != ForcingMode::none) {
      jx += T(0.5) * force_x;
      jy += T(0.5) * force_y;
      jz += T(0.5) * force_z;
    }
    const T inverse_density = T(1) / density;
    const T vx = jx * inverse_density;
    const T vy = jy * inverse_density;
    const T vz = jz * inverse_density;
    ux[z] = vx;
    uy[z] = vy;
    uz[z] = vz;
    jx_out[z] = jx;
    jy_out[z] = jy;
    jz_out[z] = jz;
    rest_term[z] = density - T(1.5) * (jx * vx + jy * vy + jz * vz);
    if constexpr (mode != ForcingMode::none) {
      fx[z] = force_x;
      fy[z] = force_y;
      fz[z] = force_z;
      uf[z] = T(3) * (vx * force_x + vy * force_y + vz * force_z);
    }
  }
  // Pass 2a: rest population (even only; its Guo source is -3 w_0 u.F times (1 - w+/2)).
  {
    const T* __restrict f0_in = f[0];
    T* __restrict out = nontemporal ? s.out_a.data() : dst + base;
    const T source_even = (T(1) - T(0.5) * omega_even) * T(d3q19::w_rest);
#pragma omp simd
    for (int z = z0; z < z1; ++z) {
      const T eq = T(d3q19::w_rest) * rest_term[z];
      T value = f0_in[z] - omega_even * (f0_in[z] - eq);
      if constexpr (mode != ForcingMode::none) {
        value -= source_even * uf[z];
      }
      out[z] = value;
    }
    if constexpr (nontemporal) {
      store_row<true>(dst + base + z0, out + z0, z1 - z0);
    }
  }
  // Pass 2b: the nine opposite pairs, each direction known at compile time.
  [&]<int... pair>(std::integer_sequence<int, pair...>) {
    (collide_pair<T, mode, nontemporal, pair>(src, dst, count, block, base, z0, z1, s, omega_even,
                                              omega_odd),
     ...);
  }
  (std::make_integer_sequence<int, 9>{});
}

} // namespace detail

/// One fused collide-and-stream step from `src` into `dst` over all fluid runs.
template <class T, ForcingMode mode, bool nontemporal>
void stream_collide(const LatticeBlock& block, const FluidRuns& runs, const T* src, T* dst,
                    const RelaxationRates& rates, const ForceInput<T>& force) {
  const int ny = block.interior()[1];
  const Index rows = static_cast<Index>(block.interior()[0]) * ny;
  const auto omega_even = static_cast<T>(rates.omega_even);
  const auto omega_odd = static_cast<T>(rates.omega_odd);
#pragma omp parallel
  {
    detail::RowScratch<T> scratch;
    scratch.resize(static_cast<std::size_t>(block.interior()[2]));
#pragma omp for schedule(static)
    for (Index row = 0; row < rows; ++row) {
      const int x = static_cast<int>(row / ny);
      const int y = static_cast<int>(row % ny);
      // base is the index of (x, y, 0): base + z addresses the row, the scratch arrays are
      // indexed by z.
      const Index base = block.index(x, y, 0);
      for (Index r = runs.row_begin[static_cast<std::size_t>(row)];
           r < runs.row_begin[static_cast<std::size_t>(row) + 1]; ++r) {
        const int z0 = runs.z_begin[static_cast<std::size_t>(r)];
        const int z1 = runs.z_end[static_cast<std::size_t>(r)];
        detail::stream_collide_run<T, mode, nontemporal>(src, dst, block, base, z0, z1, scratch,
                                                         force, omega_even, omega_odd);
      }
    }
    if constexpr (nontemporal) {
      streaming_store_fence();
    }
  }
}

} // namespace cortexflow::lb
