#include "analysis/particle_stress.hpp"

#include <exception>

namespace cortexflow::analysis {

std::array<double, 9>
membrane_stresslet_sum(const std::vector<std::shared_ptr<membrane::Cell>>& cells) {
  std::vector<std::array<double, 9>> per_cell(cells.size());
  std::vector<std::exception_ptr> errors(cells.size());
  const auto count = static_cast<std::int64_t>(cells.size());
#pragma omp parallel for schedule(dynamic) if (count > 1)
  for (std::int64_t k = 0; k < count; ++k) {
    const auto c = static_cast<std::size_t>(k);
    try {
      auto& cell = *cells[c];
      cell.compute_forces();
      const auto centre = cell.centroid();
      const auto& p = cell.positions();
      const auto& f = cell.forces();
      const std::array<const std::vector<double>*, 3> x = {&p.x, &p.y, &p.z};
      const std::array<const std::vector<double>*, 3> force = {&f.x, &f.y, &f.z};
      std::array<double, 9> s{};
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t b = 0; b < 3; ++b) {
          double sum = 0.0;
          for (std::size_t i = 0; i < p.size(); ++i) {
            sum += ((*x[a])[i] - centre[a]) * (*force[b])[i];
          }
          s[3 * a + b] = -sum;
        }
      }
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t b = 0; b < 3; ++b) {
          per_cell[c][3 * a + b] = 0.5 * (s[3 * a + b] + s[3 * b + a]);
        }
      }
    } catch (...) {
      errors[c] = std::current_exception();
    }
  }
  std::array<double, 9> total{};
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (errors[c]) {
      std::rethrow_exception(errors[c]);
    }
    for (std::size_t k = 0; k < 9; ++k) {
      total[k] += per_cell[c][k];
    }
  }
  return total;
}

} // namespace cortexflow::analysis
