#pragma once
// How a force enters the collision kernels: not at all, as a uniform body force, or as a
// uniform force plus a per-node field. The mode is a template parameter of the kernels, so a
// force that is off costs nothing.

#include <array>
#include <cstdint>

namespace cortexflow::lb {

enum class ForcingMode { none, uniform, field };

/// Force acting on the fluid, in lattice units (momentum per node and step).
template <class T> struct ForceInput {
  std::array<T, 3> uniform{};
  const T* field_x = nullptr; ///< per padded node, used in ForcingMode::field
  const T* field_y = nullptr;
  const T* field_z = nullptr;
  /// Per interior row (x * ny + y) of the field: 0 where the field is zero along the whole row,
  /// which then runs the kernel without it (three read streams fewer); nullptr: every row reads
  /// it. The immersed-boundary coupling keeps these flags (LBFluid::forced_rows), so the cost
  /// of cells does not grow with the lattice.
  const std::uint8_t* forced_rows = nullptr;
};

} // namespace cortexflow::lb
