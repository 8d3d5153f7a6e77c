#include "parallel/cartesian_decomposition.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <utility>

namespace cortexflow::parallel {

namespace {

/// Nodes of block `coord` when n nodes are split into `parts` blocks: the first n % parts
/// blocks get one node more.
int block_extent(int n, int parts, int coord) {
  return n / parts + (coord < n % parts ? 1 : 0);
}

int block_offset(int n, int parts, int coord) {
  return coord * (n / parts) + std::min(coord, n % parts);
}

} // namespace

std::array<int, 3> CartesianDecomposition::offset_of(const std::array<int, 3>& block_coords) const {
  std::array<int, 3> result{};
  for (std::size_t a = 0; a < 3; ++a) {
    result[a] = block_offset(global_shape[a], grid[a], block_coords[a]);
  }
  return result;
}

std::array<int, 3> CartesianDecomposition::extent_of(const std::array<int, 3>& block_coords) const {
  std::array<int, 3> result{};
  for (std::size_t a = 0; a < 3; ++a) {
    result[a] = block_extent(global_shape[a], grid[a], block_coords[a]);
  }
  return result;
}

int CartesianDecomposition::block_coordinate(int axis, int node) const {
  const auto a = static_cast<std::size_t>(axis);
  const int n = global_shape[a];
  const int parts = grid[a];
  // The first n % parts blocks have n / parts + 1 nodes, the others n / parts.
  const int large = n / parts + 1;
  const int remainder = n % parts;
  if (node < remainder * large) {
    return node / large;
  }
  return remainder + (node - remainder * large) / (n / parts);
}

std::vector<int> neighbour_ranks(const CartesianDecomposition& decomposition,
                                 const std::array<bool, 3>& periodic) {
  std::vector<int> ranks;
  const int own = decomposition.rank_at(decomposition.coords);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      std::array<int, 3> block = decomposition.coords;
      bool inside = true;
      for (const auto& [axis, step] : {std::pair<std::size_t, int>{0, dx}, {1, dy}}) {
        const int n = decomposition.grid[axis];
        int coordinate = block[axis] + step;
        if (coordinate < 0 || coordinate >= n) {
          if (!periodic[axis]) {
            inside = false;
            break;
          }
          coordinate = (coordinate + n) % n;
        }
        block[axis] = coordinate;
      }
      const int rank = inside ? decomposition.rank_at(block) : own;
      if (rank != own) {
        ranks.push_back(rank);
      }
    }
  }
  std::sort(ranks.begin(), ranks.end());
  ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
  return ranks;
}

CartesianDecomposition decompose(const std::array<int, 3>& global_shape,
                                 const std::array<bool, 3>& periodic, int ranks, int rank,
                                 const std::array<bool, 3>& splittable) {
  if (ranks < 1 || rank < 0 || rank >= ranks) {
    throw_parameter_error("CartesianDecomposition", "rank", rank,
                          "0 <= rank < ranks = " + std::to_string(ranks));
  }
  const int nx = global_shape[0];
  const int ny = global_shape[1];
  const int nz = global_shape[2];
  // Halo nodes per block: a split axis adds two planes of the block's cross-section.
  double best_cost = std::numeric_limits<double>::infinity();
  std::array<int, 3> best{0, 0, 1};
  for (int px = ranks; px >= 1; --px) {
    if (ranks % px != 0) {
      continue;
    }
    const int py = ranks / px;
    if (px > nx || py > ny || (px > 1 && !splittable[0]) || (py > 1 && !splittable[1])) {
      continue;
    }
    const double bx = static_cast<double>(nx) / px;
    const double by = static_cast<double>(ny) / py;
    const double cost = (px > 1 ? 2.0 * by * nz : 0.0) + (py > 1 ? 2.0 * bx * nz : 0.0);
    if (cost < best_cost) {
      best_cost = cost;
      best = {px, py, 1};
    }
  }
  if (best[0] == 0) {
    std::ostringstream allowed;
    allowed << "a count that splits the lattice (" << nx << ", " << ny << ", " << nz
            << ") into px x py blocks of at least one node, px * py = ranks, px <= " << nx
            << ", py <= " << ny << " (z is not split"
            << (!splittable[0] || !splittable[1]
                    ? "; nor are the axes of the Lees-Edwards shear, which must lie on one rank: "
                      "with mpiexec, shear along or across z so that x or y can be split"
                    : "")
            << "); run fewer ranks or a larger box";
    throw_parameter_error("LBFluid", "number of MPI ranks", ranks, allowed.str());
  }
  CartesianDecomposition d;
  d.grid = best;
  d.global_shape = global_shape;
  d.coords = d.coords_of(rank);
  d.offset = d.offset_of(d.coords);
  d.extent = d.extent_of(d.coords);
  for (std::size_t a = 0; a < 2; ++a) {
    const int p = d.grid[a];
    if (p == 1) {
      continue; // closed inside the rank (periodic) or a wall on both faces
    }
    for (int side = 0; side < 2; ++side) {
      std::array<int, 3> other = d.coords;
      other[a] += side == 0 ? -1 : 1;
      if (other[a] < 0 || other[a] >= p) {
        if (!periodic[a]) {
          continue;
        }
        other[a] = (other[a] + p) % p;
      }
      d.neighbours[a][static_cast<std::size_t>(side)] = other[0] * d.grid[1] + other[1];
    }
  }
  return d;
}

} // namespace cortexflow::parallel
