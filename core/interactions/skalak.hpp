#pragma once
// Skalak(shear_modulus, area_dilation): Skalak's law on the membrane triangles
// (triangle_elasticity.hpp); G_s the small-strain shear modulus, C the area dilation
// parameter, area modulus K_s = G_s (1 + 2C).

#include "interactions/interaction.hpp"

namespace cortexflow::interactions {

/// ParameterError unless shear_modulus > 0 and area_dilation >= 0.
std::unique_ptr<Interaction> make_skalak(double shear_modulus, double area_dilation);

} // namespace cortexflow::interactions
