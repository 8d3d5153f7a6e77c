#pragma once
// One entry of the time-step pipeline (DESIGN.md section 1): every enabled effect is one
// object; its wall time is accumulated by the System and reported per step. An effect that is
// not enabled is not in the pipeline and costs nothing. One virtual call per effect and step;
// never per node.

#include <cstdint>
#include <functional>
#include <string>

namespace cortexflow::system {

struct Effect {
  std::string name;
  /// Runs the effect; the argument is the integrator step about to be completed.
  std::function<void(std::int64_t)> apply;
  /// The effect runs on steps with step % period == phase (e.g. LB with tau = k time_step
  /// runs every k-th step; a check every 100 steps runs at the end of each 100).
  int period = 1;
  int phase = 0;
};

} // namespace cortexflow::system
