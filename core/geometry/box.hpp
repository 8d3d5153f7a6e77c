#pragma once
// The simulation box: an axis-aligned cuboid [0, L_x) x [0, L_y) x [0, L_z), periodic or not
// along each axis, with sheared periodic images along one axis under Lees-Edwards boundary
// conditions (geometry/lees_edwards.hpp; the System keeps their state current every step).

#include "geometry/lees_edwards.hpp"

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

  /// The Lees-Edwards images at the current time (inactive: plain periodic images).
  [[nodiscard]] const ShearedImages& sheared_images() const { return sheared_images_; }
  /// ParameterError unless both axes are periodic and distinct.
  void set_sheared_images(const ShearedImages& images);
  /// Box lengths of the periodic axes, 0 for the others (the minimum-image periods).
  [[nodiscard]] std::array<double, 3> periods() const {
    return {periodic_[0] ? lengths_[0] : 0.0, periodic_[1] ? lengths_[1] : 0.0,
            periodic_[2] ? lengths_[2] : 0.0};
  }

private:
  Vector3 lengths_;
  std::array<bool, 3> periodic_;
  ShearedImages sheared_images_;
};

} // namespace cortexflow::geometry
