#pragma once
// Memory copy bandwidth of this machine, measured in the same run as the LB kernels so that
// their fraction of the bandwidth roofline is meaningful (DESIGN.md section 8).

#include <cstddef>

namespace cortexflow::benchmarks {

/// Best copy bandwidth in bytes/s over `repetitions` copies of two arrays of `doubles`
/// elements with the current number of OpenMP threads. Bytes counted as read + write
/// (16 per element, the STREAM "copy" convention; write-allocate traffic is not counted, the
/// same convention as the 304 B per D3Q19 update in double).
double copy_bandwidth(std::size_t doubles, int repetitions);

} // namespace cortexflow::benchmarks
