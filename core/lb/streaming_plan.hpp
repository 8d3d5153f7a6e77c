#pragma once
// Everything push streaming needs besides the bulk kernel, precomputed once from the boundary
// mask (DESIGN.md section 2, step 4):
//  - the runs of consecutive fluid nodes along z that the fused stream-collide kernel visits,
//    so that the kernel has no branch per node and never touches solid nodes;
//  - periodic closure inside the kernel: along periodic x and y that are not split over MPI
//    ranks the kernel pushes straight into the periodic image (its row pointers wrap, at no
//    cost per node); along periodic z what leaves a row through an end lands in the row's halo
//    slot and the kernel moves it to the other end of the row right away (in cache). A single
//    block therefore needs no halo pass; along a split axis the kernel pushes into the halo
//    planes and the halo exchange (lb/halo_exchange.hpp) moves them to the neighbour block;
//  - the halfway bounce-back links: a population pushed from fluid node x into a solid node
//    y = x + c_i comes back to x as direction -c_i in the same step (Ladd 1994; Krueger et al.
//    2017, section 5.2.3), which puts the no-slip wall halfway between x and y.
// Populations are addressed by "slots": slot = i * padded_count + node.

#include "lb/lattice_block.hpp"
#include "lb/node_moments.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace cortexflow::lb {

/// A list of slot-to-slot copies applied in order: data[to[k]] = data[from[k]].
struct SlotCopyList {
  std::vector<Index> from;
  std::vector<Index> to;

  [[nodiscard]] std::size_t size() const { return from.size(); }
  [[nodiscard]] bool empty() const { return from.empty(); }
  template <class T> void apply(T* data) const {
    const std::size_t n = from.size();
    const Index* f = from.data();
    const Index* t = to.data();
#pragma omp parallel for schedule(static) if (n > 16384)
    for (std::size_t k = 0; k < n; ++k) {
      data[t[k]] = data[f[k]];
    }
  }
};

/// Bounce-back links at moving walls (Ladd, J. Fluid Mech. 271, 285 (1994); Krueger et al.
/// 2017, eq. 5.26): f_-i(x) <- f_i(x) - 2 w_i rho_w (c_i . u_w) / c_s^2, with the wall density
/// rho_w taken as the density of the fluid node x at the start of the step (the density
/// correction that keeps the wall term proportional to the local mass).
struct MovingWallLinks {
  std::vector<Index> from;
  std::vector<Index> to;
  std::vector<Index> fluid_node;  ///< padded index of x
  std::vector<double> correction; ///< 6 w_i (c_i . u_w), lattice units

  [[nodiscard]] bool empty() const { return from.empty(); }
  /// `previous` holds the populations at the start of the step (pre-collision).
  template <class T> void apply(T* data, const T* previous, Index count) const {
    const std::size_t n = from.size();
#pragma omp parallel for schedule(static) if (n > 16384)
    for (std::size_t k = 0; k < n; ++k) {
      const double rho = node_moments(previous, count, fluid_node[k]).density;
      data[to[k]] = data[from[k]] - static_cast<T>(rho * correction[k]);
    }
  }
};

/// Pressure (density) outlet links: anti-bounce-back (Krueger et al. 2017, eq. 5.53),
///   f_-i(x) <- -f_i(x) + 2 w_i rho_out (1 + 9/2 (c_i . u)^2 - 3/2 u^2),
/// with u the velocity of the fluid node x at the start of the step (the wall velocity to first
/// order); it fixes the density at the outlet plane to rho_out.
struct PressureOutletLinks {
  std::vector<Index> from;
  std::vector<Index> to;
  std::vector<Index> fluid_node;
  std::vector<int> direction; ///< i, the direction pushed out through the face
  double density = 1.0;

  [[nodiscard]] bool empty() const { return from.empty(); }
  template <class T> void apply(T* data, const T* previous, Index count) const {
    const std::size_t n = from.size();
#pragma omp parallel for schedule(static) if (n > 16384)
    for (std::size_t k = 0; k < n; ++k) {
      const auto m = node_moments(previous, count, fluid_node[k]);
      const auto& c = d3q19::c[static_cast<std::size_t>(direction[k])];
      const double ux = m.momentum[0] / m.density;
      const double uy = m.momentum[1] / m.density;
      const double uz = m.momentum[2] / m.density;
      const double cu = c[0] * ux + c[1] * uy + c[2] * uz;
      const double usq = ux * ux + uy * uy + uz * uz;
      const double w = d3q19::w[static_cast<std::size_t>(direction[k])];
      data[to[k]] =
          -data[from[k]] + static_cast<T>(2.0 * w * density * (1.0 + 4.5 * cu * cu - 1.5 * usq));
    }
  }
};

/// What a face of a non-periodic box axis is: a wall at rest (default), a velocity inlet
/// (velocity per face node, lattice units; bounce-back with that wall velocity, Krueger et al.
/// 2017, sec. 5.3.3) or a pressure outlet (density, anti-bounce-back).
struct OpenFace {
  enum class Kind { wall, velocity, pressure };
  Kind kind = Kind::wall;
  /// Per node of the face, indexed by its two tangential coordinates (b, c) in axis order:
  /// b * n_c + c.
  std::vector<std::array<double, 3>> velocity;
  double density = 1.0;
};

/// Faces as 2 * axis + side (side 0: the face at coordinate 0, side 1: at the far end).
using OpenFaces = std::array<OpenFace, 6>;

/// Runs [z_begin, z_end) of fluid nodes, grouped by row (x, y) in compressed-row form.
struct FluidRuns {
  std::vector<Index> row_begin; // size rows + 1; runs of row r are row_begin[r] .. row_begin[r+1]
  std::vector<int> z_begin;
  std::vector<int> z_end;
};

/// Solid status (and wall velocity) of every node of a block and its one-node halo, C order
/// over (nx + 2, ny + 2, nz + 2): a halo node has the status of the global node it stands for
/// (its periodic image, or solid beyond a box face of a non-periodic axis), whichever rank
/// owns it.
struct HaloMask {
  std::array<int, 3> interior{};
  std::vector<std::uint8_t> solid;
  /// Empty (all walls at rest) or the lattice velocity of every node.
  std::vector<std::array<double, 3>> wall_velocity;

  explicit HaloMask(const std::array<int, 3>& n)
      : interior(n), solid(static_cast<std::size_t>(n[0] + 2) * static_cast<std::size_t>(n[1] + 2) *
                           static_cast<std::size_t>(n[2] + 2)) {}
  /// Index of the node at interior coordinates x, y, z in -1 .. n.
  [[nodiscard]] std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(x + 1) * static_cast<std::size_t>(interior[1] + 2) +
            static_cast<std::size_t>(y + 1)) *
               static_cast<std::size_t>(interior[2] + 2) +
           static_cast<std::size_t>(z + 1);
  }
  [[nodiscard]] bool is_solid(int x, int y, int z) const { return solid[index(x, y, z)] != 0; }
  /// The mask of a block that is the whole lattice, from one entry per interior node (C order).
  static HaloMask single_block(const std::array<int, 3>& n, const std::vector<std::uint8_t>& solid,
                               const std::array<bool, 3>& periodic,
                               const std::vector<std::array<double, 3>>& wall_velocity = {});
};

class StreamingPlan {
public:
  /// `mask` marks the solid nodes of the block and its halo; a box face of a non-periodic
  /// axis is then a halfway wall (or the open face `open_faces` makes it). Links to solid
  /// nodes with a nonzero wall velocity become moving-wall links. `kernel_wraps[a]`: the kernel
  /// closes periodic axis a itself (the axis is not split over ranks; z always is).
  StreamingPlan(const LatticeBlock& block, const HaloMask& mask,
                const std::array<bool, 3>& periodic, const std::array<bool, 3>& kernel_wraps,
                const OpenFaces& open_faces = {});
  /// A block that is the whole lattice; `solid` has one entry per interior node (C order).
  StreamingPlan(const LatticeBlock& block, const std::vector<std::uint8_t>& solid,
                const std::array<bool, 3>& periodic)
      : StreamingPlan(block, HaloMask::single_block(block.interior(), solid, periodic), periodic,
                      periodic) {}

  [[nodiscard]] const FluidRuns& fluid_runs() const { return runs_; }
  /// Whether the kernel closes periodic z within each row.
  [[nodiscard]] bool wraps_z() const { return wrap_z_; }
  /// Index of the node where a push from (x, y, z = 0) along direction i lands; the row
  /// continues contiguously along z from there.
  [[nodiscard]] Index row_push_target(const LatticeBlock& block, int x, int y, int i) const {
    const auto& c = d3q19::c[static_cast<std::size_t>(i)];
    int tx = x + c[0];
    int ty = y + c[1];
    if (wrap_[0]) {
      tx = tx < 0 ? tx + block.interior()[0]
                  : (tx >= block.interior()[0] ? tx - block.interior()[0] : tx);
    }
    if (wrap_[1]) {
      ty = ty < 0 ? ty + block.interior()[1]
                  : (ty >= block.interior()[1] ? ty - block.interior()[1] : ty);
    }
    return block.index(tx, ty, c[2]);
  }
  [[nodiscard]] const SlotCopyList& bounce_back() const { return bounce_back_; }
  [[nodiscard]] const MovingWallLinks& moving_walls() const { return moving_walls_; }
  [[nodiscard]] const std::vector<PressureOutletLinks>& outlets() const { return outlets_; }
  [[nodiscard]] Index fluid_count() const { return fluid_count_; }

private:
  FluidRuns runs_;
  std::array<bool, 2> wrap_{}; ///< x and y wrap inside the kernel (periodic axes)
  bool wrap_z_ = false;
  SlotCopyList bounce_back_;
  MovingWallLinks moving_walls_;
  std::vector<PressureOutletLinks> outlets_;
  Index fluid_count_ = 0;
};

} // namespace cortexflow::lb
