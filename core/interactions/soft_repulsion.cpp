#include "interactions/soft_repulsion.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>

namespace cortexflow::interactions {

SoftRepulsion::SoftRepulsion(double strength, double cutoff)
    : strength_(strength), cutoff_(cutoff) {
  require_positive("SoftRepulsion", "strength", strength_);
  require_positive("SoftRepulsion", "cutoff", cutoff_);
}

template <bool with_forces>
double SoftRepulsion::run(const geometry::Box& box,
                          const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                          const std::vector<std::shared_ptr<const geometry::Shape>>& shapes) const {
  pairs_examined_ = 0;
  double energy = 0.0;
  const auto& lengths = box.lengths();
  // Bins of at least the cutoff along each axis (at least one bin).
  std::array<int, 3> bins{};
  std::array<double, 3> bin_size{};
  std::array<double, 3> period{};
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    bins[k] = std::max(1, static_cast<int>(std::floor(lengths[a] / cutoff_)));
    bin_size[k] = lengths[a] / bins[k];
    period[k] = box.is_periodic(a) ? lengths[a] : 0.0;
  }
  // Node records: (cell, node), bucketed by bin (compressed rows).
  struct Entry {
    int cell;
    int node;
  };
  const auto bin_count = static_cast<std::size_t>(bins[0]) * static_cast<std::size_t>(bins[1]) *
                         static_cast<std::size_t>(bins[2]);
  std::vector<int> bin_of;
  std::vector<Entry> entries;
  auto bin_coordinate = [&](double x, std::size_t a) {
    double wrapped = period[a] > 0.0 ? x - period[a] * std::floor(x / period[a]) : x;
    return std::clamp(static_cast<int>(std::floor(wrapped / bin_size[a])), 0, bins[a] - 1);
  };
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto& p = cells[c]->positions();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const int bx = bin_coordinate(p.x[i], 0);
      const int by = bin_coordinate(p.y[i], 1);
      const int bz = bin_coordinate(p.z[i], 2);
      bin_of.push_back((bx * bins[1] + by) * bins[2] + bz);
      entries.push_back({static_cast<int>(c), static_cast<int>(i)});
    }
  }
  std::vector<int> start(bin_count + 1, 0);
  for (int b : bin_of) {
    ++start[static_cast<std::size_t>(b) + 1];
  }
  for (std::size_t b = 0; b < bin_count; ++b) {
    start[b + 1] += start[b];
  }
  std::vector<Entry> sorted(entries.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < entries.size(); ++k) {
      sorted[static_cast<std::size_t>(fill[static_cast<std::size_t>(bin_of[k])]++)] = entries[k];
    }
  }
  auto position = [&](const Entry& e) {
    const auto& p = cells[static_cast<std::size_t>(e.cell)]->positions();
    const auto i = static_cast<std::size_t>(e.node);
    return std::array<double, 3>{p.x[i], p.y[i], p.z[i]};
  };
  // Node-node pairs of different cells: each bin against itself and its neighbour bins, every
  // pair once (the entry with the smaller index in the sorted list acts).
  for (int bx = 0; bx < bins[0]; ++bx) {
    for (int by = 0; by < bins[1]; ++by) {
      for (int bz = 0; bz < bins[2]; ++bz) {
        const int home = (bx * bins[1] + by) * bins[2] + bz;
        // Distinct neighbour bins (with few bins along an axis, wrapped offsets coincide).
        std::vector<int> neighbours;
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dz = -1; dz <= 1; ++dz) {
              std::array<int, 3> b = {bx + dx, by + dy, bz + dz};
              bool valid = true;
              for (std::size_t a = 0; a < 3; ++a) {
                if (b[a] < 0 || b[a] >= bins[a]) {
                  if (period[a] > 0.0) {
                    b[a] = (b[a] + bins[a]) % bins[a];
                  } else {
                    valid = false;
                  }
                }
              }
              if (valid) {
                neighbours.push_back((b[0] * bins[1] + b[1]) * bins[2] + b[2]);
              }
            }
          }
        }
        std::sort(neighbours.begin(), neighbours.end());
        neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
        for (int i = start[static_cast<std::size_t>(home)];
             i < start[static_cast<std::size_t>(home) + 1]; ++i) {
          const Entry& a = sorted[static_cast<std::size_t>(i)];
          const auto pa = position(a);
          for (int other : neighbours) {
            for (int j = start[static_cast<std::size_t>(other)];
                 j < start[static_cast<std::size_t>(other) + 1]; ++j) {
              if (j <= i) {
                continue; // each pair once
              }
              const Entry& b = sorted[static_cast<std::size_t>(j)];
              if (b.cell == a.cell) {
                continue;
              }
              ++pairs_examined_;
              const auto pb = position(b);
              std::array<double, 3> d{};
              for (std::size_t k = 0; k < 3; ++k) {
                d[k] = membrane::minimum_image(pa[k] - pb[k], period[k]);
              }
              const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
              if (r >= cutoff_) {
                continue;
              }
              const double s = 1.0 - r / cutoff_;
              energy += strength_ * s * s;
              if constexpr (with_forces) {
                if (r > 0.0) {
                  // F_a = -dU/dr d/r with dU/dr = -2 strength s / cutoff: repulsive.
                  const double f = 2.0 * strength_ * s / (cutoff_ * r);
                  auto& fa = cells[static_cast<std::size_t>(a.cell)]->mutable_forces();
                  auto& fb = cells[static_cast<std::size_t>(b.cell)]->mutable_forces();
                  const auto ia = static_cast<std::size_t>(a.node);
                  const auto ib = static_cast<std::size_t>(b.node);
                  fa.x[ia] += f * d[0];
                  fa.y[ia] += f * d[1];
                  fa.z[ia] += f * d[2];
                  fb.x[ib] -= f * d[0];
                  fb.y[ib] -= f * d[1];
                  fb.z[ib] -= f * d[2];
                }
              }
            }
          }
        }
      }
    }
  }
  // Node-shape repulsion: r is the signed distance; the normal from central differences.
  const double h = 1e-6 * cutoff_;
  for (const auto& shape : shapes) {
    for (const auto& cell : cells) {
      const auto& p = cell->positions();
      for (std::size_t i = 0; i < p.size(); ++i) {
        const geometry::Vector3 x(p.x[i], p.y[i], p.z[i]);
        const double r = shape->signed_distance(x);
        if (r >= cutoff_) {
          continue;
        }
        // Also inside the solid (r < 0), so that a node that got there is pushed back out.
        const double s = 1.0 - r / cutoff_;
        energy += strength_ * s * s;
        if constexpr (with_forces) {
          std::array<double, 3> gradient{};
          for (int a = 0; a < 3; ++a) {
            geometry::Vector3 up = x;
            geometry::Vector3 down = x;
            up[a] += h;
            down[a] -= h;
            gradient[static_cast<std::size_t>(a)] =
                (shape->signed_distance(up) - shape->signed_distance(down)) / (2.0 * h);
          }
          const double f = 2.0 * strength_ * s / cutoff_;
          auto& forces = cell->mutable_forces();
          forces.x[i] += f * gradient[0];
          forces.y[i] += f * gradient[1];
          forces.z[i] += f * gradient[2];
        }
      }
    }
  }
  return energy;
}

double
SoftRepulsion::add_forces(const geometry::Box& box,
                          const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                          const std::vector<std::shared_ptr<const geometry::Shape>>& shapes) const {
  return run<true>(box, cells, shapes);
}

double
SoftRepulsion::energy(const geometry::Box& box,
                      const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                      const std::vector<std::shared_ptr<const geometry::Shape>>& shapes) const {
  return run<false>(box, cells, shapes);
}

} // namespace cortexflow::interactions
