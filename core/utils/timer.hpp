#pragma once
// Wall-clock accumulation for the per-effect timings reported by System::timings().

#include <chrono>
#include <cstdint>

namespace cortexflow {

/// Accumulates wall time and call count of one pipeline effect since the last reset.
class AccumulatingTimer {
public:
  using Clock = std::chrono::steady_clock;

  void add(Clock::duration elapsed) {
    seconds_ += std::chrono::duration<double>(elapsed).count();
    ++calls_;
  }
  void reset() {
    seconds_ = 0.0;
    calls_ = 0;
  }
  [[nodiscard]] double seconds() const { return seconds_; }
  [[nodiscard]] std::int64_t calls() const { return calls_; }

private:
  double seconds_ = 0.0;
  std::int64_t calls_ = 0;
};

} // namespace cortexflow
