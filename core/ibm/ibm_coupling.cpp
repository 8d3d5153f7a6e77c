#include "ibm/ibm_coupling.hpp"

#include "lb/node_moments.hpp"
#include "parallel/reductions.hpp"
#include "utils/errors.hpp"

#include <cmath>
#include <sstream>

namespace cortexflow::ibm {

using lb::Index;

namespace {

PointStencil point_stencil(Kernel kernel, const lb::LBFluid& fluid, const membrane::Vertex& x,
                           std::size_t node, std::size_t cell) {
  const auto& block = fluid.block();
  const auto& global = block.global_shape();
  const auto& offset = block.offset();
  const auto& extent = block.interior();
  const double a = fluid.units().parameters().agrid;
  const auto& periodic = fluid.box().periodic();
  PointStencil s;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    // Lattice nodes sit at (i + 1/2) agrid.
    s.axes[axis] = axis_stencil(kernel, x[axis] / a - 0.5);
    for (int k = 0; k < support(kernel); ++k) {
      int g = s.axes[axis].first + k;
      if (g < 0 || g >= global[axis]) {
        if (!periodic[axis]) {
          std::ostringstream message;
          message << "IBM: node " << node << " of cell " << cell << " at coordinate " << x[axis]
                  << " along axis " << axis
                  << " has kernel support outside the box (a non-periodic face); keep cells at "
                     "least "
                  << support(kernel) / 2.0 << " lattice spacings from the box faces";
          throw SimulationError(message.str());
        }
        g = ((g % global[axis]) + global[axis]) % global[axis];
      }
      const int l = g - offset[axis];
      s.local[axis][static_cast<std::size_t>(k)] = l >= 0 && l < extent[axis] ? l : -1;
    }
  }
  return s;
}

/// Calls function(lx, ly, lz, weight) for every lattice node of the stencil that this rank
/// owns, with the 3D kernel weight phi(dx) phi(dy) phi(dz).
template <class Function>
inline void for_each_owned_node(const PointStencil& s, int width, Function&& function) {
  for (int i = 0; i < width; ++i) {
    const int lx = s.local[0][static_cast<std::size_t>(i)];
    if (lx < 0) {
      continue;
    }
    for (int j = 0; j < width; ++j) {
      const int ly = s.local[1][static_cast<std::size_t>(j)];
      if (ly < 0) {
        continue;
      }
      const double wxy = s.axes[0].weight[static_cast<std::size_t>(i)] *
                         s.axes[1].weight[static_cast<std::size_t>(j)];
      for (int k = 0; k < width; ++k) {
        const int lz = s.local[2][static_cast<std::size_t>(k)];
        if (lz >= 0) {
          function(lx, ly, lz, wxy * s.axes[2].weight[static_cast<std::size_t>(k)]);
        }
      }
    }
  }
}

} // namespace

void Coupling::spread(lb::LBFluid& fluid,
                      const std::vector<std::shared_ptr<membrane::Cell>>& cells) {
  const double a = fluid.units().parameters().agrid;
  const double to_lattice = fluid.units().force_density_to_lattice() / (a * a * a);
  const int width = support(kernel_);
  const auto& block = fluid.block();
  stencils_valid_ = true;
  fluid.visit_fields([&](auto* /*populations*/, auto* fx, auto* fy, auto* fz) {
    using T = std::remove_pointer_t<decltype(fx)>;
    for (std::size_t k = touched_.size(); k-- > 0;) {
      const auto slot = static_cast<std::size_t>(touched_[k]);
      fx[slot] = static_cast<T>(previous_[k][0]);
      fy[slot] = static_cast<T>(previous_[k][1]);
      fz[slot] = static_cast<T>(previous_[k][2]);
    }
    touched_.clear();
    previous_.clear();
    const auto slots = static_cast<std::size_t>(block.padded_count());
    if (spread_stamp_.size() != slots) {
      spread_stamp_.assign(slots, 0);
      spread_epoch_ = 0;
    }
    if (++spread_epoch_ == 0) { // wrapped around: forget every stamp
      std::fill(spread_stamp_.begin(), spread_stamp_.end(), 0U);
      spread_epoch_ = 1;
    }
    stencils_.resize(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const auto& cell = *cells[c];
      const auto& p = cell.positions();
      const auto& f = cell.forces();
      stencils_[c].resize(cell.node_count());
      for (std::size_t n = 0; n < cell.node_count(); ++n) {
        stencils_[c][n] = point_stencil(kernel_, fluid, p.at(n), n, c);
        for_each_owned_node(stencils_[c][n], width, [&](int lx, int ly, int lz, double w) {
          const auto slot = static_cast<std::size_t>(block.index(lx, ly, lz));
          // The value before this spread is kept once per slot (the first touch), however many
          // membrane nodes share it.
          if (spread_stamp_[slot] != spread_epoch_) {
            spread_stamp_[slot] = spread_epoch_;
            touched_.push_back(static_cast<std::int64_t>(slot));
            previous_.push_back({static_cast<double>(fx[slot]), static_cast<double>(fy[slot]),
                                 static_cast<double>(fz[slot])});
          }
          fx[slot] += static_cast<T>(w * to_lattice * f.x[n]);
          fy[slot] += static_cast<T>(w * to_lattice * f.y[n]);
          fz[slot] += static_cast<T>(w * to_lattice * f.z[n]);
        });
      }
    }
  });
}

interactions::NodeArrays Coupling::interpolate(lb::LBFluid& fluid,
                                               const membrane::Cell& cell) const {
  std::vector<PointStencil> stencils(cell.node_count());
  const auto& p = cell.positions();
  for (std::size_t node = 0; node < cell.node_count(); ++node) {
    stencils[node] = point_stencil(kernel_, fluid, p.at(node), node, 0);
  }
  new_velocity_epoch(fluid);
  return interpolate(fluid, cell, stencils);
}

void Coupling::new_velocity_epoch(const lb::LBFluid& fluid) const {
  const auto count = static_cast<std::size_t>(fluid.block().padded_count());
  if (velocity_stamp_.size() != count) {
    velocity_stamp_.assign(count, 0);
    velocity_cache_.resize(count);
    velocity_epoch_ = 0;
  }
  if (++velocity_epoch_ == 0) { // wrapped around: forget every stamp
    std::fill(velocity_stamp_.begin(), velocity_stamp_.end(), 0U);
    velocity_epoch_ = 1;
  }
}

interactions::NodeArrays Coupling::interpolate(lb::LBFluid& fluid, const membrane::Cell& cell,
                                               const std::vector<PointStencil>& stencils) const {
  const int width = support(kernel_);
  const auto& block = fluid.block();
  const Index count = block.padded_count();
  const auto& solid = fluid.local_solid_mask();
  const auto& n = block.interior();
  const double to_physical = 1.0 / fluid.units().velocity_to_lattice();
  const double force_to_lattice = fluid.units().force_density_to_lattice();
  const auto& ext = fluid.units().parameters().ext_force_density;
  const std::array<double, 3> uniform = {ext[0] * force_to_lattice, ext[1] * force_to_lattice,
                                         ext[2] * force_to_lattice};
  std::vector<double> sums(3 * cell.node_count(), 0.0);
  const std::uint32_t epoch = velocity_epoch_;
  fluid.visit_fields([&](auto* populations, auto* fx, auto* fy, auto* fz) {
    for (std::size_t node = 0; node < cell.node_count(); ++node) {
      for_each_owned_node(stencils[node], width, [&](int lx, int ly, int lz, double w) {
        const auto interior = static_cast<std::size_t>((Index{lx} * n[1] + ly) * n[2] + lz);
        if (solid[interior] != 0) {
          return; // solid nodes are at rest
        }
        const Index slot = block.index(lx, ly, lz);
        const auto q = static_cast<std::size_t>(slot);
        // The lattice node's velocity is computed once per epoch (one fluid state) and shared
        // by every membrane node whose kernel covers it: a fine membrane has many nodes per
        // lattice cell, and the 19 populations are the expensive part.
        if (velocity_stamp_[q] != epoch) {
          const auto m = lb::node_moments(populations, count, slot);
          // Half-force corrected velocity (j + F/2) / rho.
          const std::array<double, 3> force = {uniform[0] + static_cast<double>(fx[q]),
                                               uniform[1] + static_cast<double>(fy[q]),
                                               uniform[2] + static_cast<double>(fz[q])};
          for (std::size_t axis = 0; axis < 3; ++axis) {
            velocity_cache_[q][axis] =
                (m.momentum[axis] + 0.5 * force[axis]) / m.density * to_physical;
          }
          velocity_stamp_[q] = epoch;
        }
        const auto& u = velocity_cache_[q];
        sums[3 * node] += w * u[0];
        sums[3 * node + 1] += w * u[1];
        sums[3 * node + 2] += w * u[2];
      });
    }
  });
  parallel::sum_over_ranks_in_place(sums);
  interactions::NodeArrays u(cell.node_count());
  for (std::size_t node = 0; node < cell.node_count(); ++node) {
    u.x[node] = sums[3 * node];
    u.y[node] = sums[3 * node + 1];
    u.z[node] = sums[3 * node + 2];
  }
  return u;
}

namespace {

/// A node that would move by half a lattice spacing or more in one step (or by a non-finite
/// amount) leaves the regime in which the kernel's interpolation means anything: stop with the
/// cell, the node and the step, before the positions change (the last state is kept).
void check_moves(const interactions::NodeArrays& u, double dt, double agrid, std::size_t cell,
                 std::int64_t step) {
  for (std::size_t node = 0; node < u.size(); ++node) {
    const double move =
        dt * std::sqrt(u.x[node] * u.x[node] + u.y[node] * u.y[node] + u.z[node] * u.z[node]);
    if (!(move < 0.5 * agrid)) {
      std::ostringstream message;
      message << "IBM: node " << node << " of cell " << cell << " would move by " << move
              << " (>= half a lattice spacing, " << 0.5 * agrid << ") in step " << step
              << "; the membrane is too stiff or the flow too fast for the time step: lower "
                 "the moduli or the velocity, refine tau, or sub-step the membrane "
                 "(system.membrane_substeps)";
      throw SimulationError(message.str());
    }
  }
}

} // namespace

void Coupling::advect(lb::LBFluid& fluid, const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                      std::int64_t step) {
  const double tau = fluid.units().parameters().tau;
  const double agrid = fluid.units().parameters().agrid;
  const bool cached = stencils_valid_ && stencils_.size() == cells.size();
  new_velocity_epoch(fluid);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto& cell = cells[c];
    const auto u = cached && stencils_[c].size() == cell->node_count()
                       ? interpolate(fluid, *cell, stencils_[c])
                       : interpolate(fluid, *cell);
    check_moves(u, tau, agrid, c, step);
    cell->advance(u, tau);
  }
  stencils_valid_ = false;
}

void Coupling::advect_substepped(lb::LBFluid& fluid,
                                 const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                                 std::int64_t step, int substeps,
                                 const std::function<void()>& recompute_forces) {
  if (substeps <= 1) {
    advect(fluid, cells, step);
    return;
  }
  const auto& p = fluid.units().parameters();
  const double tau = p.tau;
  const double agrid = p.agrid;
  const double dt = tau / substeps;
  const bool cached = stencils_valid_ && stencils_.size() == cells.size();
  new_velocity_epoch(fluid);
  // Per cell: U0, F0 and the self-mobility m of every node.
  std::vector<interactions::NodeArrays> velocity(cells.size());
  std::vector<interactions::NodeArrays> first_force(cells.size());
  std::vector<std::vector<double>> mobility(cells.size());
  const int width = support(kernel_);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto& cell = *cells[c];
    const bool reuse = cached && stencils_[c].size() == cell.node_count();
    velocity[c] = reuse ? interpolate(fluid, cell, stencils_[c]) : interpolate(fluid, cell);
    first_force[c] = cell.forces();
    mobility[c].resize(cell.node_count());
    for (std::size_t node = 0; node < cell.node_count(); ++node) {
      double squares = 1.0;
      for (std::size_t axis = 0; axis < 3; ++axis) {
        const AxisStencil a =
            reuse ? stencils_[c][node].axes[axis]
                  : axis_stencil(kernel_, cell.positions().at(node)[axis] / agrid - 0.5);
        double sum = 0.0;
        for (int k = 0; k < width; ++k) {
          sum += a.weight[static_cast<std::size_t>(k)] * a.weight[static_cast<std::size_t>(k)];
        }
        squares *= sum;
      }
      mobility[c][node] = tau * squares / (2.0 * p.density * agrid * agrid * agrid);
    }
  }
  stencils_valid_ = false;
  interactions::NodeArrays u;
  for (int k = 0; k < substeps; ++k) {
    if (k > 0) {
      recompute_forces();
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      auto& cell = *cells[c];
      const auto& f = cell.forces();
      const auto& f0 = first_force[c];
      const auto& u0 = velocity[c];
      const auto& m = mobility[c];
      u = u0;
      for (std::size_t node = 0; node < u.size(); ++node) {
        u.x[node] += m[node] * (f.x[node] - f0.x[node]);
        u.y[node] += m[node] * (f.y[node] - f0.y[node]);
        u.z[node] += m[node] * (f.z[node] - f0.z[node]);
      }
      check_moves(u, tau, agrid, c, step);
      cell.advance(u, dt);
    }
  }
}

} // namespace cortexflow::ibm
