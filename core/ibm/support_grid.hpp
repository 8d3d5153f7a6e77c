#pragma once
// The kernel supports of a group of membrane nodes (one cell, or the points one rank received
// under the routed coupling) as a small dense box of this rank's lattice: the bounding box of
// the owned lattice nodes the group's stencils touch, in local interior coordinates.
//
// Why: spreading node by node adds into the fluid's force field at scattered lattice slots and
// must remember each slot's first value (a cache miss per contribution on a large lattice);
// interpolating node by node computes each lattice node's velocity from 19 population arrays
// in the order the membrane nodes come. In the box, contributions add into dense arrays that
// stay in cache; the box is then walked once in memory order (z fastest, as the lattice), so
// that every touched slot is read and written once, in runs of neighbouring addresses, both
// when the forces go into the fluid and when the velocities come out of it.

#include "ibm/kernels.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cortexflow::ibm {

/// The support of the kernel around one membrane node: per axis the first global node and the
/// weights; local[a][k] is the node's local interior coordinate, or -1 where this rank does not
/// own it.
struct PointStencil {
  std::array<AxisStencil, 3> axes;
  std::array<std::array<int, 4>, 3> local{};
};

struct SupportGrid {
  std::array<int, 3> origin{}; ///< local interior coordinates of the box's first node
  std::array<int, 3> shape{};  ///< nodes per axis (0: the group touches nothing here)
  /// Per box node: the spread force (lattice units) and then, after the LB step, the
  /// interpolation velocity (physical units).
  std::vector<double> x, y, z;
  std::vector<std::uint8_t> touched; ///< 1 where a stencil of the group has weight
  /// The touched nodes in memory order (collect()): their lattice slots, box nodes and
  /// interior indices (C order, for the solid mask).
  std::vector<std::int64_t> slots;
  std::vector<std::uint32_t> box_nodes;
  std::vector<std::int64_t> interior_nodes;

  [[nodiscard]] std::size_t node(int lx, int ly, int lz) const {
    return (static_cast<std::size_t>(lx - origin[0]) * static_cast<std::size_t>(shape[1]) +
            static_cast<std::size_t>(ly - origin[1])) *
               static_cast<std::size_t>(shape[2]) +
           static_cast<std::size_t>(lz - origin[2]);
  }
  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(shape[0]) * static_cast<std::size_t>(shape[1]) *
           static_cast<std::size_t>(shape[2]);
  }

  /// The box of the owned support nodes of `stencils` (kernel width `width`), zeroed and
  /// with no node touched.
  void reset(const std::vector<PointStencil>& stencils, int width) {
    std::array<int, 3> low{};
    std::array<int, 3> high{};
    low.fill(1 << 30);
    high.fill(-1);
    for (const auto& s : stencils) {
      for (std::size_t axis = 0; axis < 3; ++axis) {
        for (int k = 0; k < width; ++k) {
          const int l = s.local[axis][static_cast<std::size_t>(k)];
          if (l >= 0) {
            low[axis] = std::min(low[axis], l);
            high[axis] = std::max(high[axis], l);
          }
        }
      }
    }
    for (std::size_t axis = 0; axis < 3; ++axis) {
      origin[axis] = high[axis] < 0 ? 0 : low[axis];
      shape[axis] = high[axis] < 0 ? 0 : high[axis] - low[axis] + 1;
    }
    if (shape[0] == 0 || shape[1] == 0 || shape[2] == 0) {
      shape = {0, 0, 0};
    }
    const std::size_t n = size();
    x.assign(n, 0.0);
    y.assign(n, 0.0);
    z.assign(n, 0.0);
    touched.assign(n, 0);
    slots.clear();
    box_nodes.clear();
    interior_nodes.clear();
  }

  /// Lists the touched nodes (slots, box_nodes, interior_nodes) for a block whose slot of
  /// (x, y, z) is index(x, y, z) and whose interior extents are `interior`.
  template <class Block> void collect(const Block& block) {
    slots.clear();
    box_nodes.clear();
    interior_nodes.clear();
    const auto& n = block.interior();
    for_each_touched([&](std::size_t q, int lx, int ly, int lz) {
      slots.push_back(block.index(lx, ly, lz));
      box_nodes.push_back(static_cast<std::uint32_t>(q));
      interior_nodes.push_back((std::int64_t{lx} * n[1] + ly) * n[2] + lz);
    });
  }

  /// Calls function(box node, lx, ly, lz) for every touched node, in memory order.
  template <class Function> void for_each_touched(Function&& function) const {
    std::size_t q = 0;
    for (int i = 0; i < shape[0]; ++i) {
      for (int j = 0; j < shape[1]; ++j) {
        for (int k = 0; k < shape[2]; ++k, ++q) {
          if (touched[q] != 0) {
            function(q, origin[0] + i, origin[1] + j, origin[2] + k);
          }
        }
      }
    }
  }
};

} // namespace cortexflow::ibm
