#include "analysis/fourier_amplitudes.hpp"

#include "utils/errors.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <mutex>

namespace cortexflow::analysis {

std::vector<double> fourier_amplitudes(std::span<const double> samples) {
  const std::size_t n = samples.size();
  if (n == 0) {
    throw ParameterError("fourier_amplitudes: samples is empty; allowed: at least one sample");
  }
  std::vector<double> input(samples.begin(), samples.end());
  std::vector<std::complex<double>> spectrum(n / 2 + 1);
  {
    // FFTW's planner is not thread-safe; only fftw_execute is. FFTW_ESTIMATE: the profile has a
    // few dozen points, measuring a plan would cost more than the transform.
    static std::mutex planner;
    const std::scoped_lock lock(planner);
    fftw_plan plan =
        fftw_plan_dft_r2c_1d(static_cast<int>(n), input.data(),
                             reinterpret_cast<fftw_complex*>(spectrum.data()), FFTW_ESTIMATE);
    fftw_execute(plan);
    fftw_destroy_plan(plan);
  }
  std::vector<double> amplitudes(spectrum.size());
  const double scale = 1.0 / static_cast<double>(n);
  for (std::size_t m = 0; m < spectrum.size(); ++m) {
    // Modes 1 .. (n-1)/2 appear twice in the full spectrum (m and n - m), hence the factor 2.
    const bool paired = m > 0 && 2 * m != n;
    amplitudes[m] = (paired ? 2.0 : 1.0) * std::abs(spectrum[m]) * scale;
  }
  return amplitudes;
}

} // namespace cortexflow::analysis
