// Lees-Edwards boundary conditions for the lattice (geometry/lees_edwards.hpp), applied after
// the push stream: the kernel closes the shear-plane normal n periodically, so what arrived in
// the plane n = 0 along directions with c_n = +1 left the plane n = N - 1 of the same box. Under
// Lees-Edwards it left the image below, which is displaced by -offset along the shear
// direction s and moves with -velocity: the node the population really comes from sits at
// s + offset in the primary plane, between lattice nodes. Following Wagner & Pagonabarraga
// (J. Stat. Phys. 107, 521 (2002)) and the form ESPResSo uses, every such population is
//  1. interpolated along s at the shifted position (the arrived row is the source row shifted
//     by c_s, so the row itself is interpolated), by cubic Lagrange interpolation (see
//     interpolation_weights: its weights keep the row's sum, so mass is conserved exactly), and
//  2. Galilean shifted by the image's velocity Delta = -velocity (plane n = N - 1 and the image
//     above: +velocity) through the equilibrium, f_i += f_i^eq(rho, u + Delta) - f_i^eq(rho, u)
//     (Krueger et al. 2017, eq. 3.54), with rho and u = (j + F/2) / rho of the source node at the
//     start of the step (interpolated the same way). The non-equilibrium part is unchanged, as
//     it is under a Galilean transformation to first order.
// For a steady linear shear the populations do not vary along s, the interpolation is exact and
// the corrected populations are those of a node with the image's velocity: the profile is
// linear to round-off (testsuite/python/test_lees_edwards.py).

#include "lb/d3q19.hpp"
#include "lb/lb_fluid.hpp"
#include "parallel/communicator.hpp"
#include "parallel/exchange.hpp"
#include "parallel/reductions.hpp"
#include "utils/errors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace cortexflow::lb {

namespace {

/// The three axes of a Lees-Edwards lattice: shear direction, normal, and the third.
struct ShearAxes {
  std::size_t s, n, t;
  explicit ShearAxes(const geometry::ShearedImages& images)
      : s(static_cast<std::size_t>(images.shear_direction)),
        n(static_cast<std::size_t>(images.normal)), t(3 - s - n) {}
};

int wrap(int value, int period) {
  const int r = value % period;
  return r < 0 ? r + period : r;
}

/// Weights of the nodes -1, 0, 1, 2 for the value at fraction f in [0, 1) between nodes 0 and
/// 1: cubic Lagrange interpolation. Its weights sum to 1 for every f, so the shifted row keeps
/// its sum (mass and momentum), and its error is O(h^4): linear interpolation (weights 1 - f,
/// f) smooths the row with a variance f (1 - f) per crossing, an extra diffusion of up to
/// 1/8 lattice units at the face, as large as the fluid's own viscosity at tau = 1 (measured
/// on a capsule that straddles the face: Taylor deformation 2.4 % above the same capsule away
/// from it with linear weights).
std::array<double, 4> interpolation_weights(double f) {
  return {-f * (f - 1.0) * (f - 2.0) / 6.0, (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0,
          -(f + 1.0) * f * (f - 2.0) / 2.0, (f + 1.0) * f * (f - 1.0) / 6.0};
}

} // namespace

void LBFluid::check_lees_edwards(const geometry::ShearedImages& images) const {
  if (!images.active() || !attached()) {
    return;
  }
  const ShearAxes axes(images);
  for (const std::size_t axis : {axes.s, axes.n}) {
    if (decomposition_.split(static_cast<int>(axis))) {
      throw ParameterError(
          "lees_edwards: the lattice is split over MPI ranks along axis " + std::to_string(axis) +
          ", one of the shear's axes, which must lie whole on every rank: set the Lees-Edwards "
          "boundary conditions before attaching the fluid (system.lb = ...), with a shear "
          "along or across z so that x or y can be split");
    }
  }
  // A row along s of a sheared plane is interpolated as a whole: it must be all fluid or all
  // solid (a wall normal to the third axis is fine, an obstacle cut by the plane is not).
  // Each rank looks at its rows; the ranks agree on the outcome.
  const auto& n = block_->interior();
  std::string failure;
  for (const int plane : {0, n[axes.n] - 1}) {
    for (int b = 0; b < n[axes.t]; ++b) {
      int solid_count = 0;
      for (int a = 0; a < n[axes.s]; ++a) {
        std::array<int, 3> x{};
        x[axes.s] = a;
        x[axes.n] = plane;
        x[axes.t] = b;
        solid_count += solid_[(static_cast<std::size_t>(x[0]) * static_cast<std::size_t>(n[1]) +
                               static_cast<std::size_t>(x[1])) *
                                  static_cast<std::size_t>(n[2]) +
                              static_cast<std::size_t>(x[2])] != 0
                           ? 1
                           : 0;
      }
      if (failure.empty() && solid_count != 0 && solid_count != n[axes.s]) {
        failure = "lees_edwards: a boundary cuts the sheared face (plane " + std::to_string(plane) +
                  " along the shear-plane normal, row " +
                  std::to_string(b + decomposition_.offset[axes.t]) +
                  "): obstacles must keep clear of the faces whose images slide";
      }
    }
  }
  if (parallel::agree_on_failure(failure)) {
    throw ParameterError(failure);
  }
}

void LBFluid::apply_lees_edwards(const geometry::ShearedImages& images) {
  require_attached("apply_lees_edwards");
  const ShearAxes axes(images);
  const auto& n = block_->interior();
  const int ns = n[axes.s];
  const int nn = n[axes.n];
  const int nt = n[axes.t];
  const Index count = block_->padded_count();
  const double agrid = units_.parameters().agrid;
  const double offset = images.offset / agrid;
  const double velocity = images.velocity * units_.velocity_to_lattice();
  const double to_lattice = units_.force_density_to_lattice();
  const auto& ext = units_.parameters().ext_force_density;
  const bool field = has_force_density_field();
  const auto node_at = [&](int a, int plane, int b) {
    std::array<int, 3> x{};
    x[axes.s] = a;
    x[axes.n] = plane;
    x[axes.t] = b;
    return std::array<Index, 2>{block_->index(x[0], x[1], x[2]),
                                (Index{x[0]} * n[1] + x[1]) * n[2] + x[2]}; // slot, interior index
  };
  double flux = 0.0;
  std::visit(
      [&](auto& storage) {
        using T = typename std::decay_t<decltype(storage.populations)>::value_type;
        T* data = storage.populations.data();
        // The state at the start of the step (the second buffer after the swap).
        const T* previous = storage.next_populations.data();
        // Moments of the source plane's rows b = -1 .. nt (index b + 1): the rows next to the
        // block along the third axis come from the neighbour ranks when it is split.
        std::vector<double> rho(static_cast<std::size_t>(ns) * static_cast<std::size_t>(nt + 2));
        std::array<std::vector<double>, 3> u;
        for (auto& component : u) {
          component.assign(rho.size(), 0.0);
        }
        std::vector<double> row(static_cast<std::size_t>(ns));
        for (const int side : {0, 1}) {
          // side 0: plane 0 receives c_n = +1 from the image below (source plane N - 1, at
          // s + offset, velocity -v); side 1: plane N - 1 receives c_n = -1 from above.
          const int plane = side == 0 ? 0 : nn - 1;
          const int source_plane = side == 0 ? nn - 1 : 0;
          const int arriving = side == 0 ? 1 : -1;
          const double shift = side == 0 ? offset : -offset;
          const double delta = side == 0 ? -velocity : velocity;
          const double whole = std::floor(shift);
          const double fraction = shift - whole;
          const int k0 = wrap(static_cast<int>(std::fmod(whole, static_cast<double>(ns))), ns);
          const auto weights = interpolation_weights(fraction);
          for (int b = 0; b < nt; ++b) {
            for (int a = 0; a < ns; ++a) {
              const auto [slot, interior] = node_at(a, source_plane, b);
              const std::size_t q = static_cast<std::size_t>(b + 1) * static_cast<std::size_t>(ns) +
                                    static_cast<std::size_t>(a);
              const auto m = node_moments(previous, count, slot);
              rho[q] = m.density;
              for (std::size_t axis = 0; axis < 3; ++axis) {
                double force = ext[axis] * to_lattice;
                if (field) {
                  force += static_cast<double>(
                      storage.force_field[axis][static_cast<std::size_t>(slot)]);
                }
                // A solid source node has no velocity (its row is solid throughout).
                u[axis][q] = solid_[static_cast<std::size_t>(interior)] != 0
                                 ? 0.0
                                 : (m.momentum[axis] + 0.5 * force) / m.density;
              }
            }
          }
          fill_moment_halo(axes.t, ns, nt, rho, u);
          // Per weight j and node a: where along s the arrived row is read (at[j][a]) and
          // where the source node's moments are, for each c_s = -1, 0, 1 (source[c_s + 1]).
          std::array<std::vector<int>, 4> at;
          std::array<std::array<std::vector<int>, 4>, 3> source;
          for (std::size_t j = 0; j < 4; ++j) {
            at[j].resize(static_cast<std::size_t>(ns));
            for (std::size_t c = 0; c < 3; ++c) {
              source[c][j].resize(static_cast<std::size_t>(ns));
            }
            for (int a = 0; a < ns; ++a) {
              const int from = wrap(a + k0 + static_cast<int>(j) - 1, ns);
              at[j][static_cast<std::size_t>(a)] = from;
              for (std::size_t k = 0; k < 3; ++k) {
                source[k][j][static_cast<std::size_t>(a)] =
                    wrap(from - (static_cast<int>(k) - 1), ns);
              }
            }
          }
          // Slots along a row of s are a fixed stride apart.
          const Index stride = node_at(1 % ns, plane, 0)[0] - node_at(0, plane, 0)[0];
          for (int i = 1; i < d3q19::q; ++i) {
            const auto& c = d3q19::c[static_cast<std::size_t>(i)];
            if (c[axes.n] != arriving) {
              continue;
            }
            const double w = d3q19::w[static_cast<std::size_t>(i)];
            const int cs = c[axes.s];
            const int ct = c[axes.t];
            const auto& moment_at = source[cs < 0 ? 0U : (cs == 0 ? 1U : 2U)];
            for (int b = 0; b < nt; ++b) {
              const auto [first_slot, first_interior] = node_at(0, plane, b);
              if (solid_[static_cast<std::size_t>(first_interior)] != 0) {
                continue; // a solid row (check_lees_edwards: all or nothing)
              }
              T* population = data + i * count + first_slot;
              for (int a = 0; a < ns; ++a) {
                row[static_cast<std::size_t>(a)] = static_cast<double>(population[a * stride]);
              }
              const std::size_t moment_row =
                  static_cast<std::size_t>(b - ct + 1) * static_cast<std::size_t>(ns);
              const double* rho_row = rho.data() + moment_row;
              const double* ux = u[0].data() + moment_row;
              const double* uy = u[1].data() + moment_row;
              const double* uz = u[2].data() + moment_row;
              const double* us_row = u[axes.s].data() + moment_row;
              for (int a = 0; a < ns; ++a) {
                // The arrived row at a + shift, and the source node's moments at
                // a - c_s + shift along s, row b - c_t.
                const auto k = static_cast<std::size_t>(a);
                double value = 0.0;
                double density = 0.0;
                double cu = 0.0;
                double us = 0.0;
                for (std::size_t j = 0; j < 4; ++j) {
                  const auto r = static_cast<std::size_t>(at[j][k]);
                  const auto q = static_cast<std::size_t>(moment_at[j][k]);
                  value += weights[j] * row[r];
                  density += weights[j] * rho_row[q];
                  cu += weights[j] * (c[0] * ux[q] + c[1] * uy[q] + c[2] * uz[q]);
                  us += weights[j] * us_row[q];
                }
                // f^eq(rho, u + Delta e_s) - f^eq(rho, u), expanded (eq. 3.54).
                const double correction =
                    w * density *
                    (3.0 * cs * delta + 4.5 * (2.0 * cu * cs * delta + cs * cs * delta * delta) -
                     1.5 * (2.0 * us * delta + delta * delta));
                population[a * stride] = static_cast<T>(value + correction);
                // Momentum along s through the upper face (lattice units): what left the
                // upper plane upwards arrived in plane 0 (the row as it came, before the
                // shift), and what comes back down is the corrected value.
                flux += side == 0 ? cs * row[k] : -cs * (value + correction);
              }
            }
          }
        }
      },
      storage_);
  face_momentum_ += flux;
  face_area_nodes_ = static_cast<double>(ns) * static_cast<double>(nt);
  ++face_stress_steps_;
}

void LBFluid::fill_moment_halo(std::size_t axis, int ns, int nt, std::vector<double>& rho,
                               std::array<std::vector<double>, 3>& u) const {
  const auto row = static_cast<std::size_t>(ns);
  const auto copy_row = [&](std::size_t from, std::size_t to) {
    std::copy_n(rho.begin() + static_cast<std::ptrdiff_t>(from * row), row,
                rho.begin() + static_cast<std::ptrdiff_t>(to * row));
    for (auto& component : u) {
      std::copy_n(component.begin() + static_cast<std::ptrdiff_t>(from * row), row,
                  component.begin() + static_cast<std::ptrdiff_t>(to * row));
    }
  };
  const auto last = static_cast<std::size_t>(nt); // row nt - 1 sits at index nt
  if (!decomposition_.split(static_cast<int>(axis))) {
    copy_row(last, 0);                             // row -1 is row nt - 1
    copy_row(1, static_cast<std::size_t>(nt) + 1); // row nt is row 0
    return;
  }
  // Split along the third axis: the lower neighbour needs this block's first row (as its row
  // nt) and the upper neighbour its last (as its row -1); with two blocks both are one rank,
  // which gets [first, last] in that order.
  const int lower = decomposition_.neighbours[axis][0];
  const int upper = decomposition_.neighbours[axis][1];
  const auto pack = [&](std::size_t index, std::vector<double>& out) {
    out.insert(out.end(), rho.begin() + static_cast<std::ptrdiff_t>(index * row),
               rho.begin() + static_cast<std::ptrdiff_t>((index + 1) * row));
    for (const auto& component : u) {
      out.insert(out.end(), component.begin() + static_cast<std::ptrdiff_t>(index * row),
                 component.begin() + static_cast<std::ptrdiff_t>((index + 1) * row));
    }
  };
  const auto unpack = [&](const double* in, std::size_t index) {
    std::copy_n(in, row, rho.begin() + static_cast<std::ptrdiff_t>(index * row));
    for (std::size_t k = 0; k < 3; ++k) {
      std::copy_n(in + (k + 1) * row, row, u[k].begin() + static_cast<std::ptrdiff_t>(index * row));
    }
  };
  std::vector<std::vector<double>> send(static_cast<std::size_t>(parallel::world_size()));
  if (lower >= 0) {
    pack(1, send[static_cast<std::size_t>(lower)]);
  }
  if (upper >= 0) {
    pack(last, send[static_cast<std::size_t>(upper)]);
  }
  const auto received = parallel::exchange(send);
  const std::size_t block = 4 * row;
  if (upper >= 0) {
    // The upper neighbour's first row: the first block it sent (it is our upper, we its lower).
    unpack(received[static_cast<std::size_t>(upper)].data(), static_cast<std::size_t>(nt) + 1);
  }
  if (lower >= 0) {
    // The lower neighbour's last row: the second block if it is our upper neighbour too.
    const double* in =
        received[static_cast<std::size_t>(lower)].data() + (lower == upper ? block : 0);
    unpack(in, 0);
  }
}

double LBFluid::lees_edwards_shear_stress() const {
  if (face_stress_steps_ == 0) {
    return 0.0;
  }
  // The flux along +n of s-momentum is -sigma_sn: per node of the face and per LB step it is
  // the stress in lattice units, which are physical ones times tau^2 / agrid^2 (the mass unit
  // makes lattice densities the physical ones, lb_parameters.hpp).
  // Collective: the face is spread over the ranks along the third axis.
  const double momentum = parallel::sum_over_ranks(face_momentum_);
  const double area = parallel::sum_over_ranks(face_area_nodes_);
  const double lattice = -momentum / (area * static_cast<double>(face_stress_steps_));
  const auto& p = units_.parameters();
  return lattice * p.agrid * p.agrid / (p.tau * p.tau);
}

} // namespace cortexflow::lb
