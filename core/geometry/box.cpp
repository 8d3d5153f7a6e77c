#include "geometry/box.hpp"

#include "utils/errors.hpp"

#include <string>

namespace cortexflow::geometry {

Box::Box(const Vector3& lengths, const std::array<bool, 3>& periodic)
    : lengths_(lengths), periodic_(periodic) {
  static constexpr std::array<const char*, 3> names = {"box_l[0]", "box_l[1]", "box_l[2]"};
  for (int axis = 0; axis < 3; ++axis) {
    require_positive("System", names[static_cast<std::size_t>(axis)], lengths_[axis]);
  }
}

void Box::set_sheared_images(const ShearedImages& images) {
  if (images.active()) {
    const int s = images.shear_direction;
    const int n = images.normal;
    if (s < 0 || s > 2 || n < 0 || n > 2 || s == n) {
      throw ParameterError("lees_edwards: shear_direction and shear_plane_normal must be two "
                           "different axes");
    }
    for (const int axis : {s, n}) {
      if (!is_periodic(axis)) {
        throw ParameterError(std::string("lees_edwards: the box must be periodic along the ") +
                             (axis == s ? "shear direction" : "shear-plane normal") + " (axis " +
                             std::to_string(axis) + "); set periodicity there");
      }
    }
    require_finite("lees_edwards", "pos_offset", images.offset);
    require_finite("lees_edwards", "shear_velocity", images.velocity);
  }
  sheared_images_ = images;
}

} // namespace cortexflow::geometry
