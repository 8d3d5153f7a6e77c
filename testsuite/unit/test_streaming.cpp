// Push streaming with periodic halo closure and halfway bounce-back, run through the real
// kernel with zero relaxation rates (then the collision is the identity and only streaming
// remains).

#include "lb/d3q19.hpp"
#include "lb/stream_collide.hpp"
#include "lb/streaming_plan.hpp"
#include "utils/aligned_allocator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace cortexflow::lb;

struct Streamer {
  LatticeBlock block;
  StreamingPlan plan;
  cortexflow::AlignedVector<double> a, b;

  Streamer(std::array<int, 3> n, const std::vector<std::uint8_t>& solid,
           std::array<bool, 3> periodic)
      : block(n), plan(block, solid, periodic),
        a(static_cast<std::size_t>(block.padded_count()) * d3q19::q, background),
        b(a.size(), background) {}

  // A uniform background keeps every density positive, so the (zero-rate) collision stays
  // finite; markers are added on top of it.
  static constexpr double background = 1.0;

  void step() {
    stream_collide<double, ForcingMode::none>(block, plan, a.data(), b.data(),
                                              RelaxationRates{0.0, 0.0}, ForceInput<double>{});
    a.swap(b);
    plan.bounce_back().apply(a.data());
  }
  double& at(int i, int x, int y, int z) {
    return a[static_cast<std::size_t>(i * block.padded_count() + block.index(x, y, z))];
  }
};

int wrap(int v, int n) {
  return ((v % n) + n) % n;
}

TEST(Streaming, EveryPopulationMovesOneLinkPerStep) {
  const std::array<int, 3> n = {5, 4, 3};
  Streamer s(n, std::vector<std::uint8_t>(60, 0), {true, true, true});
  for (int i = 0; i < d3q19::q; ++i) {
    s.at(i, 0, 0, 0) += 1.0 + i;
  }
  s.step();
  for (int i = 0; i < d3q19::q; ++i) {
    const auto& c = d3q19::c[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(s.at(i, wrap(c[0], n[0]), wrap(c[1], n[1]), wrap(c[2], n[2])),
                     Streamer::background + 1.0 + i)
        << i;
  }
}

TEST(Streaming, PopulationsReturnAroundThePeriodicBox) {
  const int length = 6;
  Streamer s({length, length, length}, std::vector<std::uint8_t>(216, 0), {true, true, true});
  for (int i = 0; i < d3q19::q; ++i) {
    s.at(i, 2, 3, 1) += 1.0 + i;
  }
  for (int n = 0; n < length; ++n) {
    s.step();
  }
  double total = Streamer::background * d3q19::q * length * length * length;
  for (int i = 0; i < d3q19::q; ++i) {
    EXPECT_DOUBLE_EQ(s.at(i, 2, 3, 1), Streamer::background + 1.0 + i) << i;
    total += 1.0 + i;
  }
  // Nothing was duplicated on the way: the interior holds exactly the start values.
  double interior = 0.0;
  for (int i = 0; i < d3q19::q; ++i) {
    for (int x = 0; x < length; ++x) {
      for (int y = 0; y < length; ++y) {
        for (int z = 0; z < length; ++z) {
          interior += s.at(i, x, y, z);
        }
      }
    }
  }
  EXPECT_DOUBLE_EQ(interior, total);
}

TEST(Streaming, HalfwayBounceBackReflectsAtSolidNodes) {
  // Solid layer at y = 0; a population heading into it comes back reversed one step later.
  const std::array<int, 3> n = {3, 4, 3};
  std::vector<std::uint8_t> solid(36, 0);
  for (int x = 0; x < 3; ++x) {
    for (int z = 0; z < 3; ++z) {
      solid[static_cast<std::size_t>(x) * 4 * 3 + static_cast<std::size_t>(z)] = 1;
    }
  }
  Streamer s(n, solid, {true, true, true});
  const int down = 4;      // c = (0, -1, 0)
  const int down_east = 8; // c = (-1, -1, 0)
  s.at(down, 1, 1, 1) += 2.0;
  s.at(down_east, 1, 1, 1) += 3.0;
  s.step();
  EXPECT_DOUBLE_EQ(s.at(d3q19::opposite(down), 1, 1, 1), Streamer::background + 2.0);
  EXPECT_DOUBLE_EQ(s.at(d3q19::opposite(down_east), 1, 1, 1), Streamer::background + 3.0);
}

TEST(Streaming, NonPeriodicAxisActsAsHalfwayWall) {
  const std::array<int, 3> n = {2, 3, 2};
  Streamer s(n, std::vector<std::uint8_t>(12, 0), {true, false, true});
  const int up = 3; // c = (0, 1, 0)
  s.at(up, 0, 2, 0) += 5.0;
  s.step();
  EXPECT_DOUBLE_EQ(s.at(d3q19::opposite(up), 0, 2, 0), Streamer::background + 5.0);
}

// The collision reads the force field only on the rows flagged as forced (forcing.hpp): where
// the field is zero along a row, the kernel without it gives the same result, so a run with the
// flags equals one that reads the field everywhere, for TRT and MRT: bit for bit with a uniform
// body force, to round-off without one.
template <CollisionModel model> void expect_flagged_rows_give_the_same_bits(double uniform) {
  const std::array<int, 3> n = {4, 5, 6};
  const LatticeBlock block(n);
  const StreamingPlan plan(block, std::vector<std::uint8_t>(120, 0), {true, true, true});
  const auto count = static_cast<std::size_t>(block.padded_count());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> near_one(0.9, 1.1);
  std::uniform_real_distribution<double> small(-1e-3, 1e-3);
  cortexflow::AlignedVector<double> in(count * d3q19::q);
  for (auto& f : in) {
    f = near_one(random) / d3q19::q;
  }
  std::array<cortexflow::AlignedVector<double>, 3> field;
  std::vector<std::uint8_t> forced(static_cast<std::size_t>(n[0] * n[1]), 0);
  for (auto& component : field) {
    component.assign(count, 0.0);
  }
  for (int x = 0; x < n[0]; ++x) {
    for (int y = 0; y < n[1]; ++y) {
      if ((x + 2 * y) % 3 != 0) {
        continue; // a row without force
      }
      forced[static_cast<std::size_t>(x) * static_cast<std::size_t>(n[1]) +
             static_cast<std::size_t>(y)] = 1;
      for (int z = 1; z < n[2] - 1; ++z) {
        for (auto& component : field) {
          component[static_cast<std::size_t>(block.index(x, y, z))] = small(random);
        }
      }
    }
  }
  RelaxationRates rates = relaxation_rates(model, 0.8, 3.0 / 16.0);
  rates.gamma_bulk = 0.3;
  rates.gamma_shear = -0.25;
  ForceInput<double> force;
  force.uniform = {uniform, -0.5 * uniform, 0.0};
  force.field_x = field[0].data();
  force.field_y = field[1].data();
  force.field_z = field[2].data();
  cortexflow::AlignedVector<double> everywhere(in.size(), 0.0);
  cortexflow::AlignedVector<double> flagged(in.size(), 0.0);
  stream_collide<double, ForcingMode::field, model>(block, plan, in.data(), everywhere.data(),
                                                    rates, force);
  force.forced_rows = forced.data();
  stream_collide<double, ForcingMode::field, model>(block, plan, in.data(), flagged.data(), rates,
                                                    force);
  if (uniform != 0.0) {
    EXPECT_EQ(std::memcmp(everywhere.data(), flagged.data(), everywhere.size() * sizeof(double)),
              0);
  } else {
    // Without a body force the unflagged rows run the unforced kernel, whose expressions the
    // compiler contracts into other fused multiply-adds: a few units in the last place.
    double worst = 0.0;
    for (std::size_t k = 0; k < everywhere.size(); ++k) {
      worst = std::max(worst, std::abs(everywhere[k] - flagged[k]) / std::abs(everywhere[k]));
    }
    EXPECT_LE(worst, 8.0 * std::numeric_limits<double>::epsilon());
  }
  // The flags matter: a forced row marked unforced loses its force.
  forced[0] = 0;
  stream_collide<double, ForcingMode::field, model>(block, plan, in.data(), flagged.data(), rates,
                                                    force);
  EXPECT_NE(std::memcmp(everywhere.data(), flagged.data(), everywhere.size() * sizeof(double)), 0);
}

TEST(Streaming, TheFieldIsReadOnlyOnForcedRowsWithTheSameBits) {
  expect_flagged_rows_give_the_same_bits<CollisionModel::trt>(0.0);
  expect_flagged_rows_give_the_same_bits<CollisionModel::trt>(1e-4);
  expect_flagged_rows_give_the_same_bits<CollisionModel::mrt>(0.0);
  expect_flagged_rows_give_the_same_bits<CollisionModel::mrt>(1e-4);
}

} // namespace
