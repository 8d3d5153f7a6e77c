#include "lb/streaming_plan.hpp"

namespace cortexflow::lb {

namespace {

/// Wraps a padded coordinate into the interior along a periodic axis; returns false when the
/// coordinate lies outside along a non-periodic axis.
bool wrap(int& coordinate, int n, bool periodic) {
  if (coordinate >= 0 && coordinate < n) {
    return true;
  }
  if (!periodic) {
    return false;
  }
  coordinate = ((coordinate % n) + n) % n;
  return true;
}

} // namespace

HaloMask HaloMask::single_block(const std::array<int, 3>& n, const std::vector<std::uint8_t>& solid,
                                const std::array<bool, 3>& periodic,
                                const std::vector<std::array<double, 3>>& wall_velocity) {
  HaloMask mask(n);
  if (!wall_velocity.empty()) {
    mask.wall_velocity.resize(mask.solid.size());
  }
  for (int x = -1; x <= n[0]; ++x) {
    for (int y = -1; y <= n[1]; ++y) {
      for (int z = -1; z <= n[2]; ++z) {
        int wx = x;
        int wy = y;
        int wz = z;
        const std::size_t k = mask.index(x, y, z);
        if (!wrap(wx, n[0], periodic[0]) || !wrap(wy, n[1], periodic[1]) ||
            !wrap(wz, n[2], periodic[2])) {
          mask.solid[k] = 1;
          continue;
        }
        const auto node = static_cast<std::size_t>((Index{wx} * n[1] + wy) * n[2] + wz);
        mask.solid[k] = solid[node] != 0 ? 1 : 0;
        if (!wall_velocity.empty()) {
          mask.wall_velocity[k] = wall_velocity[node];
        }
      }
    }
  }
  return mask;
}

StreamingPlan::StreamingPlan(const LatticeBlock& block, const HaloMask& mask,
                             const std::array<bool, 3>& periodic,
                             const std::array<bool, 3>& kernel_wraps, const OpenFaces& open_faces) {
  const auto& n = block.interior();
  const auto& global = block.global_shape();
  const auto& offset = block.offset();
  const Index count = block.padded_count();
  auto interior_solid = [&](int x, int y, int z) { return mask.is_solid(x, y, z); };

  runs_.row_begin.reserve(static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) + 1);
  runs_.row_begin.push_back(0);
  for (int x = 0; x < n[0]; ++x) {
    for (int y = 0; y < n[1]; ++y) {
      int z = 0;
      while (z < n[2]) {
        while (z < n[2] && interior_solid(x, y, z)) {
          ++z;
        }
        const int begin = z;
        while (z < n[2] && !interior_solid(x, y, z)) {
          ++z;
        }
        if (z > begin) {
          runs_.z_begin.push_back(begin);
          runs_.z_end.push_back(z);
          fluid_count_ += z - begin;
        }
      }
      runs_.row_begin.push_back(static_cast<Index>(runs_.z_begin.size()));
    }
  }

  wrap_ = {kernel_wraps[0], kernel_wraps[1]};
  wrap_z_ = kernel_wraps[2];
  const int nz = n[2];

  std::array<int, 6> outlet_of_face{};
  outlet_of_face.fill(-1);
  for (int face = 0; face < 6; ++face) {
    if (open_faces[static_cast<std::size_t>(face)].kind == OpenFace::Kind::pressure) {
      outlet_of_face[static_cast<std::size_t>(face)] = static_cast<int>(outlets_.size());
      outlets_.emplace_back();
      outlets_.back().density = open_faces[static_cast<std::size_t>(face)].density;
    }
  }
  // The open face a link to the (local) node t leaves through: outside the global box along
  // exactly one non-periodic axis and inside along the others; -1 otherwise.
  auto face_of_link = [&](int tx, int ty, int tz) {
    const std::array<int, 3> t = {tx + offset[0], ty + offset[1], tz + offset[2]};
    int face = -1;
    for (int axis = 0; axis < 3; ++axis) {
      const auto a = static_cast<std::size_t>(axis);
      if ((t[a] >= 0 && t[a] < global[a]) || periodic[a]) {
        continue; // inside, or wrapped along a periodic axis
      }
      if (face >= 0) {
        return -1; // out through an edge or corner: a wall
      }
      face = 2 * axis + (t[a] < 0 ? 0 : 1);
    }
    return face >= 0 && open_faces[static_cast<std::size_t>(face)].kind != OpenFace::Kind::wall
               ? face
               : -1;
  };
  // Index of the face node of the fluid node (x, y, z) in the face's global velocity array.
  auto face_node = [&](int face, int x, int y, int z) {
    const std::array<int, 3> p = {x + offset[0], y + offset[1], z + offset[2]};
    const int axis = face / 2;
    const int b = axis == 0 ? 1 : 0;
    const int c = axis == 2 ? 1 : 2;
    return static_cast<std::size_t>(p[static_cast<std::size_t>(b)]) *
               static_cast<std::size_t>(global[static_cast<std::size_t>(c)]) +
           static_cast<std::size_t>(p[static_cast<std::size_t>(c)]);
  };

  // Halfway bounce-back: for fluid x with solid x + c_i, f_{-i}(x) <- the population x pushed
  // towards the solid node in the same step, read where the kernel put it.
  for (int x = 0; x < n[0]; ++x) {
    for (int y = 0; y < n[1]; ++y) {
      for (int z = 0; z < nz; ++z) {
        if (interior_solid(x, y, z)) {
          continue;
        }
        for (int i = 1; i < d3q19::q; ++i) {
          const auto& c = d3q19::c[static_cast<std::size_t>(i)];
          if (!mask.is_solid(x + c[0], y + c[1], z + c[2])) {
            continue;
          }
          const Index from = i * count + row_push_target(block, x, y, i) + z;
          const Index to = d3q19::opposite(i) * count + block.index(x, y, z);
          // The wall velocity of the solid node, if it lies in the box; a velocity inlet's
          // for links through an inlet face; other faces of non-periodic axes are at rest.
          std::array<double, 3> u{};
          const int sx = x + c[0];
          const int sy = y + c[1];
          const int sz = z + c[2];
          const int face = face_of_link(sx, sy, sz);
          if (face >= 0 &&
              open_faces[static_cast<std::size_t>(face)].kind == OpenFace::Kind::pressure) {
            auto& outlet =
                outlets_[static_cast<std::size_t>(outlet_of_face[static_cast<std::size_t>(face)])];
            outlet.from.push_back(from);
            outlet.to.push_back(to);
            outlet.fluid_node.push_back(block.index(x, y, z));
            outlet.direction.push_back(i);
            continue;
          }
          if (face >= 0) {
            u = open_faces[static_cast<std::size_t>(face)].velocity[face_node(face, x, y, z)];
          } else if (!mask.wall_velocity.empty()) {
            u = mask.wall_velocity[mask.index(sx, sy, sz)];
          }
          const double cu = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
          if (cu != 0.0) {
            moving_walls_.from.push_back(from);
            moving_walls_.to.push_back(to);
            moving_walls_.fluid_node.push_back(block.index(x, y, z));
            moving_walls_.correction.push_back(6.0 * d3q19::w[static_cast<std::size_t>(i)] * cu);
          } else {
            bounce_back_.from.push_back(from);
            bounce_back_.to.push_back(to);
          }
        }
      }
    }
  }
}

} // namespace cortexflow::lb
