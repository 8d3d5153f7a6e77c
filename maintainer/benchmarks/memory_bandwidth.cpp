#include "memory_bandwidth.hpp"

#include <algorithm>
#include <chrono>
#include <memory>

namespace cortexflow::benchmarks {

double copy_bandwidth(std::size_t doubles, int repetitions) {
  const auto n = static_cast<std::ptrdiff_t>(doubles);
  std::unique_ptr<double[]> source(new double[doubles]);
  std::unique_ptr<double[]> target(new double[doubles]);
  double* __restrict a = source.get();
  double* __restrict b = target.get();
  // First touch by the threads that later copy (same static schedule).
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    a[i] = 1.0 + static_cast<double>(i % 7);
    b[i] = 0.0;
  }
  double best = 0.0;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      b[i] = a[i];
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 16.0 * static_cast<double>(doubles) / seconds);
    std::swap(a, b);
  }
  return best;
}

} // namespace cortexflow::benchmarks
