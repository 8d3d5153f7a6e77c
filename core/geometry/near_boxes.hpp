#pragma once
// The pairs of axis-aligned bounding boxes that come within a distance of each other in a
// periodic (or partly closed) box: the cell-level neighbour search of the repulsion under MPI
// (System::repulsion_neighbourhood). A grid of bins no smaller than the largest extent plus the
// distance holds the boxes' centres; only boxes in neighbouring bins are compared, so the cost
// is linear in the box count for boxes of bounded size (the test itself is the one of a loop over
// all pairs, so the result is the same).
#include "geometry/box.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace cortexflow::geometry {

/// Whether boxes c and d (6 values each in `boxes`: low and high along x, y, z) come within
/// `distance` of each other: along every axis the centres' separation (minimum image along
/// periodic axes) is at most the half extents plus the distance.
[[nodiscard]] bool boxes_near(const std::vector<double>& boxes, std::size_t c, std::size_t d,
                              const Box& box, double distance);

/// Every pair (c, d), c < d, of `boxes` for which boxes_near holds, in increasing order of c,
/// then d. ParameterError for a size that is not a multiple of 6 or a negative distance.
[[nodiscard]] std::vector<std::array<std::size_t, 2>>
near_box_pairs(const std::vector<double>& boxes, const Box& box, double distance);

} // namespace cortexflow::geometry
