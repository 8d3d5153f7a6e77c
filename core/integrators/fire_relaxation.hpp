#pragma once
// Energy minimisation of the cells without a fluid: FIRE, the fast inertial relaxation engine
// (Bitzek, Bitzek, Gumbsch, Moseler & Koch, PRL 97, 170201 (2006)). Unit-mass nodes move by
// semi-implicit Euler under the membrane forces; the velocity is mixed towards the force
// direction, and the step grows while the power F.v stays positive and is cut (velocities
// zeroed) when it turns negative. A step never moves a node by more than a tenth of the mean
// edge length. Used to find equilibrium and stretched shapes (system.integrator.relax).

#include "membrane/cell.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace cortexflow::integrators {

struct RelaxationResult {
  bool converged = false;
  std::int64_t steps = 0;
  double max_force = 0.0;   ///< largest node force at the end
  bool interrupted = false; ///< `interrupt` asked to stop
};

/// Relaxes `cells` until the largest node force is below `force_tolerance` or `max_steps`
/// steps have passed, or `interrupt` (asked every interrupt_interval steps, if given) returns
/// true (a signal). ParameterError for max_steps < 1 or a tolerance that is not > 0.
RelaxationResult fire_relax(const std::vector<std::shared_ptr<membrane::Cell>>& cells,
                            std::int64_t max_steps, double force_tolerance,
                            const std::function<bool()>& interrupt = {});
inline constexpr std::int64_t interrupt_interval = 256;

} // namespace cortexflow::integrators
