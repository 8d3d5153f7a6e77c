#include "suspensions/packing_pushes.hpp"

#include "utils/errors.hpp"
#include "utils/vector3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cortexflow::suspensions {

namespace {

using Vec = std::array<double, 3>;

using vector3::sub;

using vector3::cross;
using vector3::dot;

/// The minimum image of a difference along the periodic axes.
Vec minimum_image(Vec d, const PackingWalls& walls) {
  for (int k = 0; k < 3; ++k) {
    if (walls.periodic[k]) {
      d[k] -= walls.box[k] * std::round(d[k] / walls.box[k]);
    }
  }
  return d;
}

/// R q (row-major R) and R^T r.
Vec rotate(const double* r, const Vec& q) {
  return {r[0] * q[0] + r[1] * q[1] + r[2] * q[2], r[3] * q[0] + r[4] * q[1] + r[5] * q[2],
          r[6] * q[0] + r[7] * q[1] + r[8] * q[2]};
}
Vec rotate_back(const double* r, const Vec& v) {
  return {r[0] * v[0] + r[3] * v[1] + r[6] * v[2], r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
          r[2] * v[0] + r[5] * v[1] + r[8] * v[2]};
}

Vec gradient_at(const std::array<GridField, 3>& g, const Vec& p) {
  return {g[0].at(p[0], p[1], p[2]), g[1].at(p[0], p[1], p[2]), g[2].at(p[0], p[1], p[2])};
}

Vec unit(const Vec& v) {
  const double length = std::sqrt(dot(v, v));
  if (!(length > 0.0)) {
    return {0.0, 0.0, 0.0};
  }
  return {v[0] / length, v[1] / length, v[2] / length};
}

/// Adds a push `force` applied at `lever` from a cell's centre to its share (translation 0..2,
/// the rotation that turns the lever by force / |lever| 3..5, the weight 6).
void accumulate(double* share, const Vec& force, const Vec& lever, double depth, double fraction) {
  const double lever2 = std::max(dot(lever, lever), 1e-12);
  const Vec torque = cross(lever, force);
  for (std::size_t k = 0; k < 3; ++k) {
    share[k] += fraction * force[k];
    share[3 + k] += fraction * torque[k] / lever2;
  }
  share[6] += depth;
}

} // namespace

void GridField::validate(const char* name) const {
  for (int k = 0; k < 3; ++k) {
    if (counts[static_cast<std::size_t>(k)] < 2 || !(spacing[static_cast<std::size_t>(k)] > 0.0)) {
      throw ParameterError(std::string("packing: ") + name +
                           ": a grid needs at least 2 nodes and a spacing > 0 along each axis");
    }
  }
  const auto size = static_cast<std::size_t>(counts[0]) * static_cast<std::size_t>(counts[1]) *
                    static_cast<std::size_t>(counts[2]);
  if (values.size() != size) {
    throw ParameterError(std::string("packing: ") + name + ": " + std::to_string(values.size()) +
                         " values for a grid of " + std::to_string(size) + " nodes");
  }
}

double GridField::at(double x, double y, double z) const {
  const std::array<double, 3> p{x, y, z};
  std::array<int, 3> base{};
  std::array<double, 3> fraction{};
  for (std::size_t k = 0; k < 3; ++k) {
    // Clamped to the grid: outside it the nearest edge value.
    const double u =
        std::clamp((p[k] - origin[k]) / spacing[k], 0.0, static_cast<double>(counts[k] - 1));
    const int i = std::min(static_cast<int>(u), counts[k] - 2);
    base[k] = i;
    fraction[k] = u - i;
  }
  const auto index = [&](int i, int j, int l) {
    return (static_cast<std::size_t>(i) * static_cast<std::size_t>(counts[1]) +
            static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(counts[2]) +
           static_cast<std::size_t>(l);
  };
  double value = 0.0;
  for (int a = 0; a < 2; ++a) {
    const double wa = a ? fraction[0] : 1.0 - fraction[0];
    for (int b = 0; b < 2; ++b) {
      const double wb = b ? fraction[1] : 1.0 - fraction[1];
      for (int c = 0; c < 2; ++c) {
        const double wc = c ? fraction[2] : 1.0 - fraction[2];
        value += wa * wb * wc * values[index(base[0] + a, base[1] + b, base[2] + c)];
      }
    }
  }
  return value;
}

double PackingWalls::distance_at(const std::array<double, 3>& point) const {
  Vec p = point;
  for (std::size_t k = 0; k < 3; ++k) {
    if (periodic[k]) {
      p[k] -= box[k] * std::floor(p[k] / box[k]);
    }
  }
  const double table = distance.at(p[0], p[1], p[2]);
  if (table >= exact_below) {
    return table;
  }
  // Near the walls: exact, where the table's interpolation errs at the kinks of the distance.
  double exact = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < 3; ++k) {
    if (!periodic[k]) {
      exact = std::min({exact, p[k], box[k] - p[k]});
    }
  }
  if (region) {
    exact = std::min(exact, region->signed_distance(geometry::Vector3(p[0], p[1], p[2])));
  }
  if (!nearest_solid.empty()) {
    // The faces of the solid nodes' cells (the bounce-back wall, halfway between a fluid and a
    // solid node): the nearest solid node of each of the 8 grid nodes around the point is a
    // candidate (the Euclidean feature transform's), the nearest cell face among them counts;
    // inside a solid cell, the table's depth.
    std::array<int, 3> base{};
    for (std::size_t k = 0; k < 3; ++k) {
      base[k] = static_cast<int>(std::floor((p[k] - distance.origin[k]) / distance.spacing[k]));
    }
    double nearest = std::numeric_limits<double>::infinity();
    const double half = 0.5 * agrid;
    const auto n1 = static_cast<std::size_t>(distance.counts[1]);
    const auto n2 = static_cast<std::size_t>(distance.counts[2]);
    const std::size_t per = static_cast<std::size_t>(distance.counts[0]) * n1 * n2;
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        for (int c = 0; c < 2; ++c) {
          std::array<int, 3> node{base[0] + a, base[1] + b, base[2] + c};
          for (std::size_t k = 0; k < 3; ++k) {
            node[k] = periodic[k] ? ((node[k] % distance.counts[k]) + distance.counts[k]) %
                                        distance.counts[k]
                                  : std::clamp(node[k], 0, distance.counts[k] - 1);
          }
          const std::size_t index =
              (static_cast<std::size_t>(node[0]) * n1 + static_cast<std::size_t>(node[1])) * n2 +
              static_cast<std::size_t>(node[2]);
          if (nearest_solid[index] < 0) {
            continue;
          }
          double squared = 0.0;
          for (std::size_t k = 0; k < 3; ++k) {
            double d = p[k] - (nearest_solid[k * per + index] + 0.5) * agrid;
            if (periodic[k]) {
              d -= box[k] * std::round(d / box[k]);
            }
            const double outside = std::max(std::abs(d) - half, 0.0);
            squared += outside * outside;
          }
          nearest = std::min(nearest, std::sqrt(squared));
        }
      }
    }
    if (std::isfinite(nearest)) {
      exact = std::min(exact, nearest > 0.0 ? nearest : std::min(table, 0.0));
    }
  }
  return std::isfinite(exact) ? exact : table;
}

Pushes packing_pushes(const std::vector<PackingShape>& shapes, const PackingWalls& walls,
                      const std::vector<int>& kinds, const std::vector<double>& centres,
                      const std::vector<double>& rotations, const std::vector<double>& scales,
                      double gap, const std::vector<std::int64_t>& pairs, std::size_t fixed_from) {
  const std::size_t count = kinds.size();
  if (centres.size() != 3 * count || rotations.size() != 9 * count || scales.size() != count ||
      pairs.size() % 2 != 0) {
    throw ParameterError("packing: " + std::to_string(count) + " cells need " +
                         std::to_string(3 * count) + " centre, " + std::to_string(9 * count) +
                         " rotation and " + std::to_string(count) +
                         " scale values and pairs of indices");
  }
  for (const int kind : kinds) {
    if (kind < 0 || static_cast<std::size_t>(kind) >= shapes.size()) {
      throw_parameter_error("packing", "kind", kind,
                            "0 <= kind < " + std::to_string(shapes.size()));
    }
  }
  for (const auto index : pairs) {
    if (index < 0 || static_cast<std::size_t>(index) >= count) {
      throw_parameter_error("packing", "pair index", index,
                            "0 <= index < " + std::to_string(count));
    }
  }
  Pushes out;
  out.translation.assign(3 * count, 0.0);
  out.rotation.assign(3 * count, 0.0);
  std::vector<double> weight(count, 0.0);
  const auto centre_of = [&](std::size_t c) {
    return Vec{centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]};
  };
  // Cell against cell: the guest's nodes in the host's table; the push, depth^2 along the host's
  // outward normal, moves the guest out and the host back by half each. Each pair's share goes
  // to its own slot (both cells' translation, rotation and weight), summed below in pair order:
  // the result does not depend on the thread count.
  const std::size_t pair_count = pairs.size() / 2;
  constexpr std::size_t slot = 14;
  std::vector<double> shares(slot * pair_count, 0.0);
  std::vector<double> pair_deepest(pair_count, 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t p = 0; p < pair_count; ++p) {
    double* share = &shares[slot * p];
    for (std::size_t side = 0; side < 2; ++side) {
      const auto host = static_cast<std::size_t>(pairs[2 * p + side]);
      const auto guest = static_cast<std::size_t>(pairs[2 * p + 1 - side]);
      // Slots: cell pairs[2p] at 0..6, cell pairs[2p + 1] at 7..13.
      double* guest_share = share + 7 * (1 - side);
      double* host_share = share + 7 * side;
      const PackingShape& host_shape = shapes[static_cast<std::size_t>(kinds[host])];
      const PackingShape& guest_shape = shapes[static_cast<std::size_t>(kinds[guest])];
      const double* host_rotation = &rotations[9 * host];
      const double* guest_rotation = &rotations[9 * guest];
      const Vec between = minimum_image(sub(centre_of(guest), centre_of(host)), walls);
      const double host_scale = scales[host];
      const double guest_scale = scales[guest];
      const double reach = host_scale * host_shape.radius + gap;
      for (std::size_t k = 0; k < guest_shape.samples.size(); k += 3) {
        const Vec q{guest_shape.samples[k], guest_shape.samples[k + 1], guest_shape.samples[k + 2]};
        const Vec lever =
            rotate(guest_rotation, {guest_scale * q[0], guest_scale * q[1], guest_scale * q[2]});
        const Vec relative{between[0] + lever[0], between[1] + lever[1], between[2] + lever[2]};
        if (dot(relative, relative) > reach * reach) {
          continue; // beyond the host's bounding sphere and the gap
        }
        const Vec body = rotate_back(host_rotation, relative);
        const Vec unscaled{body[0] / host_scale, body[1] / host_scale, body[2] / host_scale};
        const double depth =
            gap - host_scale * host_shape.distance.at(unscaled[0], unscaled[1], unscaled[2]);
        if (depth <= 0.0) {
          continue;
        }
        pair_deepest[p] = std::max(pair_deepest[p], depth);
        const Vec normal = unit(rotate(host_rotation, gradient_at(host_shape.gradient, unscaled)));
        const Vec force{depth * depth * normal[0], depth * depth * normal[1],
                        depth * depth * normal[2]};
        accumulate(guest_share, force, lever, depth, 0.5);
        accumulate(host_share, {-force[0], -force[1], -force[2]}, relative, depth, 0.5);
      }
    }
  }
  for (std::size_t p = 0; p < pair_count; ++p) {
    out.deepest = std::max(out.deepest, pair_deepest[p]);
    for (std::size_t side = 0; side < 2; ++side) {
      const auto cell = static_cast<std::size_t>(pairs[2 * p + side]);
      const double* share = &shares[slot * p + 7 * side];
      for (std::size_t k = 0; k < 3; ++k) {
        out.translation[3 * cell + k] += share[k];
        out.rotation[3 * cell + k] += share[3 + k];
      }
      weight[cell] += share[6];
    }
  }
  // Cell against the walls: pushed into the region along the walls' gradient (each cell's own
  // share, no sums across cells). Fixed cells are obstacles: where they meet the walls is theirs.
  const std::size_t moving = std::min(fixed_from, count);
  std::vector<double> wall_deepest(moving, 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t c = 0; c < moving; ++c) {
    const PackingShape& shape = shapes[static_cast<std::size_t>(kinds[c])];
    const double* rotation = &rotations[9 * c];
    const Vec centre = centre_of(c);
    std::array<double, 7> share{};
    for (std::size_t k = 0; k < shape.samples.size(); k += 3) {
      const double scale = scales[c];
      const Vec lever = rotate(rotation, {scale * shape.samples[k], scale * shape.samples[k + 1],
                                          scale * shape.samples[k + 2]});
      const Vec point{centre[0] + lever[0], centre[1] + lever[1], centre[2] + lever[2]};
      const double depth = gap - walls.distance_at(point);
      if (depth <= 0.0) {
        continue;
      }
      wall_deepest[c] = std::max(wall_deepest[c], depth);
      Vec wrapped = point;
      for (std::size_t a = 0; a < 3; ++a) {
        if (walls.periodic[a]) {
          wrapped[a] -= walls.box[a] * std::floor(wrapped[a] / walls.box[a]);
        }
      }
      const Vec normal = unit(gradient_at(walls.gradient, wrapped));
      const Vec force{depth * depth * normal[0], depth * depth * normal[1],
                      depth * depth * normal[2]};
      accumulate(share.data(), force, lever, depth, 1.0);
    }
    for (std::size_t k = 0; k < 3; ++k) {
      out.translation[3 * c + k] += share[k];
      out.rotation[3 * c + k] += share[3 + k];
    }
    weight[c] += share[6];
  }
  for (const double d : wall_deepest) {
    out.deepest = std::max(out.deepest, d);
  }
  // Averaged with the depths as weights: about the deepest violation, in the direction the
  // violations share.
  for (std::size_t c = 0; c < count; ++c) {
    if (weight[c] > 0.0) {
      for (std::size_t k = 0; k < 3; ++k) {
        out.translation[3 * c + k] /= weight[c];
        out.rotation[3 * c + k] /= weight[c];
      }
    }
  }
  return out;
}

} // namespace cortexflow::suspensions
