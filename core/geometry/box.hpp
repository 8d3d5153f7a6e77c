#pragma once
// The simulation box: an axis-aligned cuboid [0, L_x) x [0, L_y) x [0, L_z), periodic or not
// along each axis.

#include <Eigen/Core>

#include <array>

namespace cortexflow::geometry {

using Vector3 = Eigen::Vector3d;

class Box {
public:
  /// Validates: every length finite and > 0.
  Box(const Vector3& lengths, const std::array<bool, 3>& periodic);

  [[nodiscard]] const Vector3& lengths() const { return lengths_; }
  [[nodiscard]] const std::array<bool, 3>& periodic() const { return periodic_; }
  [[nodiscard]] bool is_periodic(int axis) const {
    return periodic_[static_cast<std::size_t>(axis)];
  }

private:
  Vector3 lengths_;
  std::array<bool, 3> periodic_;
};

} // namespace cortexflow::geometry
