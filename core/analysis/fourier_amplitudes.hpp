#pragma once
// Amplitudes of the real Fourier series of equally spaced samples (FFTW's real-to-complex
// transform): for r_j, j = 0 .. n-1, the amplitudes a_m, m = 0 .. n/2, of
// r_j = a_0 + sum_m a_m cos(2 pi m j / n + phase_m): a_0 the mean, a_m = 2 |c_m| / n, and the
// Nyquist mode (even n) |c_{n/2}| / n. Used by cf.analysis.tube_modes for the radius profile of a
// tube (the Rayleigh-Plateau mode analysis of doc/rayleigh_plateau.md).

#include <span>
#include <vector>

namespace cortexflow::analysis {

/// The n/2 + 1 amplitudes of `samples` (n >= 1).
std::vector<double> fourier_amplitudes(std::span<const double> samples);

} // namespace cortexflow::analysis
