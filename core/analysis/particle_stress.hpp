#pragma once
// The sum of the membranes' stresslets S = -sum_i (x_i - c) F_i^T, symmetrised (Batchelor,
// J. Fluid Mech. 41, 545 (1970)): over the averaging volume it is a suspension's particle
// stress (cortexflow.analysis.rheology). F_i are the forces of each cell's own interactions at
// its current positions (evaluated here; they stay the cells' forces), c the cell's centroid.

#include "membrane/cell.hpp"

#include <array>
#include <memory>
#include <vector>

namespace cortexflow::analysis {

/// Row-major 3 x 3 sum of the cells' stresslets. Threads over cells; the sum is taken in cell
/// order, so it does not depend on the thread count.
[[nodiscard]] std::array<double, 9>
membrane_stresslet_sum(const std::vector<std::shared_ptr<membrane::Cell>>& cells);

} // namespace cortexflow::analysis
