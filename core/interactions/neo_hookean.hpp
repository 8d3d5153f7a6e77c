#pragma once
// NeoHookean(shear_modulus): the neo-Hookean law on the membrane triangles
// (triangle_elasticity.hpp); G_s the small-strain shear modulus, area modulus 3 G_s.

#include "interactions/interaction.hpp"

namespace cortexflow::interactions {

/// ParameterError unless shear_modulus > 0.
std::unique_ptr<Interaction> make_neo_hookean(double shear_modulus);

} // namespace cortexflow::interactions
