#include "geometry/near_boxes.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>

namespace cortexflow::geometry {

bool boxes_near(const std::vector<double>& boxes, std::size_t c, std::size_t d, const Box& box,
                double distance) {
  // Lees-Edwards: across the sheared faces the images are displaced along the shear
  // direction, so along it every pair counts as near (conservative: more cells share their
  // positions, none that should is missed).
  const int sheared = box.sheared_images().active() ? box.sheared_images().shear_direction : -1;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (static_cast<int>(axis) == sheared) {
      continue;
    }
    const double low_c = boxes[6 * c + 2 * axis];
    const double high_c = boxes[6 * c + 2 * axis + 1];
    const double low_d = boxes[6 * d + 2 * axis];
    const double high_d = boxes[6 * d + 2 * axis + 1];
    double separation = 0.5 * (low_d + high_d) - 0.5 * (low_c + high_c);
    if (box.is_periodic(static_cast<int>(axis))) {
      const double period = box.lengths()[static_cast<int>(axis)];
      separation -= period * std::round(separation / period);
    }
    if (std::abs(separation) > 0.5 * (high_c - low_c) + 0.5 * (high_d - low_d) + distance) {
      return false;
    }
  }
  return true;
}

std::vector<std::array<std::size_t, 2>> near_box_pairs(const std::vector<double>& boxes,
                                                       const Box& box, double distance) {
  if (boxes.size() % 6 != 0) {
    throw ParameterError("near_box_pairs: " + std::to_string(boxes.size()) +
                         " values; allowed: 6 per box (low and high along x, y, z)");
  }
  if (!(distance >= 0.0)) {
    throw_parameter_error("near_box_pairs", "distance", distance, ">= 0");
  }
  const std::size_t n = boxes.size() / 6;
  std::vector<std::array<std::size_t, 2>> pairs;
  if (n < 2) {
    return pairs;
  }
  // Bins of at least the largest extent plus the distance along each axis: two near boxes have
  // centres at most that far apart, so they lie in the same or neighbouring bins.
  std::array<int, 3> bins{};
  std::array<double, 3> size{};
  std::array<double, 3> low{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    double extent = 0.0;
    double lowest = boxes[2 * axis];
    double highest = boxes[2 * axis];
    for (std::size_t c = 0; c < n; ++c) {
      const double centre = 0.5 * (boxes[6 * c + 2 * axis] + boxes[6 * c + 2 * axis + 1]);
      extent = std::max(extent, boxes[6 * c + 2 * axis + 1] - boxes[6 * c + 2 * axis]);
      lowest = std::min(lowest, centre);
      highest = std::max(highest, centre);
    }
    const double reach = extent + distance;
    const bool periodic = box.is_periodic(static_cast<int>(axis));
    // Periodic axes bin the wrapped centres over the period; closed ones the centres' span.
    low[axis] = periodic ? 0.0 : lowest;
    const double span = periodic ? box.lengths()[static_cast<int>(axis)] : highest - lowest;
    bins[axis] = reach > 0.0 ? std::max(1, static_cast<int>(std::floor(span / reach))) : 1;
    bins[axis] = std::min(bins[axis], static_cast<int>(n));
    if (box.sheared_images().active() &&
        static_cast<int>(axis) == box.sheared_images().shear_direction) {
      bins[axis] = 1; // every pair is near along the shear direction (boxes_near)
    }
    size[axis] = span > 0.0 ? span / bins[axis] : 1.0;
  }
  std::vector<std::array<int, 3>> bin_of(n);
  for (std::size_t c = 0; c < n; ++c) {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      double centre = 0.5 * (boxes[6 * c + 2 * axis] + boxes[6 * c + 2 * axis + 1]);
      if (box.is_periodic(static_cast<int>(axis))) {
        const double period = box.lengths()[static_cast<int>(axis)];
        centre -= period * std::floor(centre / period);
      }
      bin_of[c][axis] = std::clamp(static_cast<int>(std::floor((centre - low[axis]) / size[axis])),
                                   0, bins[axis] - 1);
    }
  }
  // Compressed rows: the boxes of each bin.
  const auto flat = [&](const std::array<int, 3>& b) {
    return (static_cast<std::size_t>(b[0]) * static_cast<std::size_t>(bins[1]) +
            static_cast<std::size_t>(b[1])) *
               static_cast<std::size_t>(bins[2]) +
           static_cast<std::size_t>(b[2]);
  };
  const std::size_t bin_count = static_cast<std::size_t>(bins[0]) *
                                static_cast<std::size_t>(bins[1]) *
                                static_cast<std::size_t>(bins[2]);
  std::vector<std::size_t> start(bin_count + 1, 0);
  for (std::size_t c = 0; c < n; ++c) {
    ++start[flat(bin_of[c]) + 1];
  }
  for (std::size_t b = 0; b < bin_count; ++b) {
    start[b + 1] += start[b];
  }
  std::vector<std::size_t> members(n);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < n; ++c) {
    members[fill[flat(bin_of[c])]++] = c;
  }
  // The neighbouring bins along each axis, each at most once (a periodic axis of one or two
  // bins wraps onto itself).
  std::array<std::vector<int>, 3> offsets;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    offsets[axis] = bins[axis] >= 3   ? std::vector<int>{-1, 0, 1}
                    : bins[axis] == 2 ? std::vector<int>{-1, 0}
                                      : std::vector<int>{0};
    if (bins[axis] == 2 && !box.is_periodic(static_cast<int>(axis))) {
      offsets[axis] = {-1, 0, 1};
    }
  }
  std::vector<std::size_t> candidates;
  for (std::size_t c = 0; c < n; ++c) {
    candidates.clear();
    for (const int a : offsets[0]) {
      for (const int b : offsets[1]) {
        for (const int e : offsets[2]) {
          std::array<int, 3> neighbour{bin_of[c][0] + a, bin_of[c][1] + b, bin_of[c][2] + e};
          bool inside = true;
          for (std::size_t axis = 0; axis < 3; ++axis) {
            if (box.is_periodic(static_cast<int>(axis))) {
              neighbour[axis] = ((neighbour[axis] % bins[axis]) + bins[axis]) % bins[axis];
            } else if (neighbour[axis] < 0 || neighbour[axis] >= bins[axis]) {
              inside = false;
            }
          }
          if (!inside) {
            continue;
          }
          const std::size_t b0 = flat(neighbour);
          for (std::size_t k = start[b0]; k < start[b0 + 1]; ++k) {
            if (members[k] > c) {
              candidates.push_back(members[k]);
            }
          }
        }
      }
    }
    std::sort(candidates.begin(), candidates.end());
    for (const std::size_t d : candidates) {
      if (boxes_near(boxes, c, d, box, distance)) {
        pairs.push_back({c, d});
      }
    }
  }
  return pairs;
}

} // namespace cortexflow::geometry
