#pragma once
// Lees-Edwards boundary conditions (Lees & Edwards, J. Phys. C 5, 1921 (1972)): the periodic
// images of the box along the shear-plane normal n slide along the shear direction s. The
// image k boxes above the primary one (k L_n along n) is displaced by k * offset along s and
// moves with k * velocity along s, so that a homogeneous shear flow u_s = velocity * y_n / L_n
// has no walls. The protocol (offset and velocity as functions of time) follows ESPResSo's
// (LinearShear, OscillatoryShear); ShearedImages is its state at one time, what the lattice,
// the coupling and the repulsion read in a step.

#include <array>
#include <cmath>
#include <string>

namespace cortexflow::geometry {

/// The sheared images at one time. shear_direction < 0: off (plain periodic images).
struct ShearedImages {
  int shear_direction = -1;
  int normal = -1;
  double offset = 0.0;   ///< displacement of the image above along s (length units)
  double velocity = 0.0; ///< velocity of the image above along s (length / time)

  [[nodiscard]] bool active() const { return shear_direction >= 0; }

  /// Which image along n the coordinate `y` (along n) lies in: floor(y / length).
  [[nodiscard]] static int image_of(double y, double length) {
    return static_cast<int>(std::floor(y / length));
  }
  /// The separation vector d = a - b turned into its nearest image: along n by whole box
  /// lengths (shifting s by the image's offset), then along s and the third axis by the
  /// plain periodic rule. `period[a]` is the box length of a periodic axis, 0 otherwise.
  void minimum_image(std::array<double, 3>& d, const std::array<double, 3>& period) const {
    const auto n = static_cast<std::size_t>(normal);
    const auto s = static_cast<std::size_t>(shear_direction);
    const double k = std::round(d[n] / period[n]);
    d[n] -= k * period[n];
    d[s] -= k * offset;
    for (std::size_t a = 0; a < 3; ++a) {
      if (a != n && period[a] > 0.0) {
        d[a] -= period[a] * std::round(d[a] / period[a]);
      }
    }
  }
  /// The primary-box position of `x` (along n in [0, L_n), along s shifted by the offset of
  /// the image it came from and wrapped), and that image's index.
  int fold(std::array<double, 3>& x, const std::array<double, 3>& period) const {
    const auto n = static_cast<std::size_t>(normal);
    const auto s = static_cast<std::size_t>(shear_direction);
    const int k = image_of(x[n], period[n]);
    x[n] -= k * period[n];
    x[s] -= k * offset;
    x[s] -= period[s] * std::floor(x[s] / period[s]);
    return k;
  }
};

/// Offset and velocity of the image above as functions of time (ESPResSo's protocols):
///  - off: no shear;
///  - linear: offset = initial_offset + shear_velocity (t - time_0), velocity = shear_velocity;
///  - oscillatory: offset = initial_offset + amplitude sin(omega (t - time_0)),
///    velocity = amplitude omega cos(omega (t - time_0)).
struct LeesEdwardsProtocol {
  enum class Kind { off, linear, oscillatory };
  Kind kind = Kind::off;
  double initial_offset = 0.0;
  double shear_velocity = 0.0;
  double amplitude = 0.0;
  double omega = 0.0;
  double time_0 = 0.0;

  /// ParameterError naming the parameter if one is not finite (or omega negative).
  void validate() const;
  [[nodiscard]] double offset(double time) const {
    switch (kind) {
    case Kind::off:
      return 0.0;
    case Kind::linear:
      return initial_offset + shear_velocity * (time - time_0);
    case Kind::oscillatory:
      return initial_offset + amplitude * std::sin(omega * (time - time_0));
    }
    return 0.0;
  }
  [[nodiscard]] double velocity(double time) const {
    switch (kind) {
    case Kind::off:
      return 0.0;
    case Kind::linear:
      return shear_velocity;
    case Kind::oscillatory:
      return amplitude * omega * std::cos(omega * (time - time_0));
    }
    return 0.0;
  }
};

/// Axis index of "x", "y" or "z"; ParameterError naming `parameter` otherwise.
int axis_index(const std::string& name, const char* parameter);

} // namespace cortexflow::geometry
