#pragma once
// The D3Q19 velocity set (Qian, d'Humieres & Lallemand 1992; Krueger et al., "The Lattice
// Boltzmann Method", 2017, table 3.3). Directions come in opposite pairs: 0 is the rest
// population and for every odd i, direction i + 1 is -c_i. The collision kernels rely on
// that ordering to form the even and odd (TRT) parts pairwise.

#include <array>

namespace cortexflow::lb::d3q19 {

inline constexpr int q = 19;
/// Square of the lattice speed of sound, c_s^2 = 1/3 in lattice units.
inline constexpr double cs2 = 1.0 / 3.0;

inline constexpr std::array<std::array<int, 3>, q> c = {{{0, 0, 0},
                                                         {1, 0, 0},
                                                         {-1, 0, 0},
                                                         {0, 1, 0},
                                                         {0, -1, 0},
                                                         {0, 0, 1},
                                                         {0, 0, -1},
                                                         {1, 1, 0},
                                                         {-1, -1, 0},
                                                         {1, -1, 0},
                                                         {-1, 1, 0},
                                                         {1, 0, 1},
                                                         {-1, 0, -1},
                                                         {1, 0, -1},
                                                         {-1, 0, 1},
                                                         {0, 1, 1},
                                                         {0, -1, -1},
                                                         {0, 1, -1},
                                                         {0, -1, 1}}};

inline constexpr double w_rest = 1.0 / 3.0;
inline constexpr double w_axis = 1.0 / 18.0;
inline constexpr double w_diagonal = 1.0 / 36.0;

inline constexpr std::array<double, q> w = {
    w_rest,     w_axis,     w_axis,     w_axis,     w_axis,     w_axis,     w_axis,
    w_diagonal, w_diagonal, w_diagonal, w_diagonal, w_diagonal, w_diagonal, w_diagonal,
    w_diagonal, w_diagonal, w_diagonal, w_diagonal, w_diagonal};

/// Index of the direction opposite to i.
constexpr int opposite(int i) {
  return i == 0 ? 0 : ((i % 2) == 1 ? i + 1 : i - 1);
}

} // namespace cortexflow::lb::d3q19
