#include "integrators/fire_relaxation.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>

namespace cortexflow::integrators {

namespace {

// FIRE's parameters as recommended by Bitzek et al. (2006).
constexpr int delay_steps = 5;
constexpr double step_increase = 1.1;
constexpr double step_decrease = 0.5;
constexpr double mixing_start = 0.1;
constexpr double mixing_decrease = 0.99;

double max_force_of(const std::vector<std::shared_ptr<membrane::Cell>>& cells) {
  double m = 0.0;
  for (const auto& cell : cells) {
    const auto& f = cell->forces();
    for (std::size_t i = 0; i < f.size(); ++i) {
      m = std::max(m, std::sqrt(f.x[i] * f.x[i] + f.y[i] * f.y[i] + f.z[i] * f.z[i]));
    }
  }
  return m;
}

double mean_edge_length(const std::vector<std::shared_ptr<membrane::Cell>>& cells) {
  double sum = 0.0;
  std::size_t count = 0;
  for (const auto& cell : cells) {
    const auto positions = cell->positions().to_vertices();
    for (const auto& [a, b] : cell->mesh().edges()) {
      const auto d = cell->mesh().edge_vector(positions, a, b);
      sum += std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 1.0;
}

} // namespace

RelaxationResult fire_relax(const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                            std::int64_t max_steps, double force_tolerance,
                            const std::function<bool()>& interrupt) {
  if (max_steps < 1) {
    throw_parameter_error("integrator.relax", "max_steps", max_steps, "an integer >= 1");
  }
  require_positive("integrator.relax", "force_tolerance", force_tolerance);
  RelaxationResult result;
  std::vector<interactions::NodeArrays> velocity;
  for (const auto& cell : cells) {
    cell->compute_forces();
    velocity.emplace_back(cell->node_count());
  }
  result.max_force = max_force_of(cells);
  if (cells.empty() || result.max_force < force_tolerance) {
    result.converged = true;
    return result;
  }
  const double length = mean_edge_length(cells);
  const double max_move = 0.1 * length;
  // First step: a displacement of 1 % of an edge, F dt^2 = 0.01 l.
  double dt = std::sqrt(0.01 * length / result.max_force);
  const double dt_max = 10.0 * dt;
  double mixing = mixing_start;
  int positive_steps = 0;
  for (result.steps = 1; result.steps <= max_steps; ++result.steps) {
    // Power P = F . v and the norms for the velocity mixing.
    double power = 0.0;
    double v_norm2 = 0.0;
    double f_norm2 = 0.0;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const auto& f = cells[c]->forces();
      const auto& v = velocity[c];
      for (std::size_t i = 0; i < f.size(); ++i) {
        power += f.x[i] * v.x[i] + f.y[i] * v.y[i] + f.z[i] * v.z[i];
        v_norm2 += v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i];
        f_norm2 += f.x[i] * f.x[i] + f.y[i] * f.y[i] + f.z[i] * f.z[i];
      }
    }
    if (power > 0.0) {
      const double scale = f_norm2 > 0.0 ? mixing * std::sqrt(v_norm2 / f_norm2) : 0.0;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const auto& f = cells[c]->forces();
        auto& v = velocity[c];
        for (std::size_t i = 0; i < f.size(); ++i) {
          v.x[i] = (1.0 - mixing) * v.x[i] + scale * f.x[i];
          v.y[i] = (1.0 - mixing) * v.y[i] + scale * f.y[i];
          v.z[i] = (1.0 - mixing) * v.z[i] + scale * f.z[i];
        }
      }
      if (++positive_steps > delay_steps) {
        dt = std::min(dt * step_increase, dt_max);
        mixing *= mixing_decrease;
      }
    } else {
      for (auto& v : velocity) {
        v.fill(0.0);
      }
      dt *= step_decrease;
      mixing = mixing_start;
      positive_steps = 0;
    }
    // Semi-implicit Euler with unit masses, each move capped at max_move.
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const auto& f = cells[c]->forces();
      auto& v = velocity[c];
      auto p = cells[c]->positions();
      for (std::size_t i = 0; i < f.size(); ++i) {
        v.x[i] += f.x[i] * dt;
        v.y[i] += f.y[i] * dt;
        v.z[i] += f.z[i] * dt;
        const double move = dt * std::sqrt(v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]);
        const double cap = move > max_move ? max_move / move : 1.0;
        p.x[i] += cap * v.x[i] * dt;
        p.y[i] += cap * v.y[i] * dt;
        p.z[i] += cap * v.z[i] * dt;
      }
      cells[c]->set_positions(std::move(p));
      cells[c]->compute_forces();
    }
    result.max_force = max_force_of(cells);
    if (result.max_force < force_tolerance) {
      result.converged = true;
      return result;
    }
    if (interrupt && result.steps % interrupt_interval == 0 && interrupt()) {
      result.interrupted = true;
      return result;
    }
  }
  result.steps = max_steps;
  return result;
}

} // namespace cortexflow::integrators
