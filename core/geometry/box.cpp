#include "geometry/box.hpp"

#include "utils/errors.hpp"

namespace cortexflow::geometry {

Box::Box(const Vector3& lengths, const std::array<bool, 3>& periodic)
    : lengths_(lengths), periodic_(periodic) {
  static constexpr std::array<const char*, 3> names = {"box_l[0]", "box_l[1]", "box_l[2]"};
  for (int axis = 0; axis < 3; ++axis) {
    require_positive("System", names[static_cast<std::size_t>(axis)], lengths_[axis]);
  }
}

} // namespace cortexflow::geometry
