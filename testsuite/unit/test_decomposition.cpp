// The Cartesian decomposition of the lattice over ranks: grids, block extents and offsets,
// neighbours, and the error for rank counts that cannot split the lattice. Pure arithmetic,
// so every rank count is tested in one process.

#include "parallel/cartesian_decomposition.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

using cortexflow::parallel::decompose;

TEST(Decomposition, OneRankOwnsTheWholeLatticeWithoutNeighbours) {
  const auto d = decompose({7, 5, 3}, {true, true, true}, 1, 0);
  EXPECT_EQ(d.grid, (std::array<int, 3>{1, 1, 1}));
  EXPECT_EQ(d.extent, (std::array<int, 3>{7, 5, 3}));
  EXPECT_EQ(d.offset, (std::array<int, 3>{0, 0, 0}));
  for (const auto& axis : d.neighbours) {
    EXPECT_EQ(axis[0], -1);
    EXPECT_EQ(axis[1], -1);
  }
}

TEST(Decomposition, TwoRanksOnACubeAreXSlabsWithPeriodicNeighbours) {
  for (int rank = 0; rank < 2; ++rank) {
    const auto d = decompose({128, 128, 128}, {true, true, true}, 2, rank);
    EXPECT_EQ(d.grid, (std::array<int, 3>{2, 1, 1}));
    EXPECT_EQ(d.extent, (std::array<int, 3>{64, 128, 128}));
    EXPECT_EQ(d.offset[0], 64 * rank);
    // Periodic: the other rank is the neighbour on both sides; y and z are closed in the rank.
    EXPECT_EQ(d.neighbours[0][0], 1 - rank);
    EXPECT_EQ(d.neighbours[0][1], 1 - rank);
    EXPECT_EQ(d.neighbours[1][0], -1);
    EXPECT_EQ(d.neighbours[2][1], -1);
  }
}

TEST(Decomposition, NonPeriodicFacesHaveNoNeighbour) {
  const auto first = decompose({30, 10, 10}, {false, true, true}, 3, 0);
  const auto last = decompose({30, 10, 10}, {false, true, true}, 3, 2);
  EXPECT_EQ(first.neighbours[0][0], -1);
  EXPECT_EQ(first.neighbours[0][1], 1);
  EXPECT_EQ(last.neighbours[0][0], 1);
  EXPECT_EQ(last.neighbours[0][1], -1);
}

TEST(Decomposition, UnevenSplitsGiveTheRemainderToTheFirstBlocks) {
  std::vector<int> extents;
  std::vector<int> offsets;
  for (int rank = 0; rank < 3; ++rank) {
    const auto d = decompose({13, 4, 4}, {true, true, true}, 3, rank);
    extents.push_back(d.extent[0]);
    offsets.push_back(d.offset[0]);
  }
  EXPECT_EQ(extents, (std::vector<int>{5, 4, 4}));
  EXPECT_EQ(offsets, (std::vector<int>{0, 5, 9}));
}

TEST(Decomposition, EveryNodeIsFoundInTheBlockThatHoldsIt) {
  // block_coordinate routes membrane nodes to ranks: it must agree with offset/extent for even
  // and uneven splits.
  for (int n : {4, 7, 13, 16, 33}) {
    for (int parts = 1; parts <= std::min(n, 5); ++parts) {
      const auto d = decompose({n, 1, 4}, {true, true, true}, parts, 0);
      ASSERT_EQ(d.grid[0], parts);
      for (int node = 0; node < n; ++node) {
        const int b = d.block_coordinate(0, node);
        const int offset = d.offset_of({b, 0, 0})[0];
        EXPECT_GE(node, offset) << n << " " << parts << " " << node;
        EXPECT_LT(node, offset + d.extent_of({b, 0, 0})[0]) << n << " " << parts << " " << node;
      }
    }
  }
}

TEST(Decomposition, TheGridMinimisesTheHaloAndNeverSplitsZ) {
  // Long in y: split y. Square in x, y with 6 ranks: 3 x 2 has less halo than 6 x 1.
  EXPECT_EQ(decompose({4, 64, 64}, {true, true, true}, 2, 0).grid, (std::array<int, 3>{1, 2, 1}));
  EXPECT_EQ(decompose({12, 12, 100}, {true, true, true}, 6, 0).grid, (std::array<int, 3>{3, 2, 1}));
  // Rank = coords[0] * grid[1] + coords[1], as MPI's row-major Cartesian order.
  const auto d = decompose({12, 12, 100}, {true, true, true}, 6, 5);
  EXPECT_EQ(d.coords, (std::array<int, 3>{2, 1, 0}));
  EXPECT_EQ(d.offset, (std::array<int, 3>{8, 6, 0}));
  EXPECT_EQ(d.extent, (std::array<int, 3>{4, 6, 100}));
  EXPECT_EQ(d.neighbours[0][1], 1); // wraps to coords (0, 1)
  EXPECT_EQ(d.neighbours[1][1], 4); // wraps to coords (2, 0)
}

TEST(Decomposition, TheBlocksTileTheLatticeExactly) {
  const std::array<int, 3> n = {11, 9, 5};
  for (int ranks : {1, 2, 3, 4, 5, 6, 8, 9, 12}) {
    std::vector<int> owner(11 * 9 * 5, -1);
    for (int rank = 0; rank < ranks; ++rank) {
      const auto d = decompose(n, {true, false, true}, ranks, rank);
      for (int x = 0; x < d.extent[0]; ++x) {
        for (int y = 0; y < d.extent[1]; ++y) {
          for (int z = 0; z < d.extent[2]; ++z) {
            auto& o = owner[static_cast<std::size_t>(
                ((d.offset[0] + x) * n[1] + d.offset[1] + y) * n[2] + d.offset[2] + z)];
            EXPECT_EQ(o, -1) << "node owned twice with " << ranks << " ranks";
            o = rank;
          }
        }
      }
    }
    for (int o : owner) {
      ASSERT_GE(o, 0) << "node owned by no rank with " << ranks << " ranks";
    }
  }
}

TEST(Decomposition, NeighbourRanksAreTheBlocksAroundEachOnceAndSymmetric) {
  // 3 x 3 blocks, periodic along x only: the middle block has all 8 others; a block on the
  // closed y face has 5 (its row and the row next to it, x wrapping).
  const std::array<int, 3> n = {9, 9, 4};
  const std::array<bool, 3> periodic = {true, false, true};
  const auto middle = decompose(n, periodic, 9, 4);
  ASSERT_EQ(middle.grid[0], 3);
  ASSERT_EQ(middle.grid[1], 3);
  EXPECT_EQ(neighbour_ranks(middle, periodic), (std::vector<int>{0, 1, 2, 3, 5, 6, 7, 8}));
  const auto face = decompose(n, periodic, 9, 0); // coords (0, 0): y = 0 is a closed face
  EXPECT_EQ(neighbour_ranks(face, periodic), (std::vector<int>{1, 3, 4, 6, 7}));
  for (int ranks : {1, 2, 3, 4, 6, 8, 9, 12}) {
    for (int rank = 0; rank < ranks; ++rank) {
      const auto d = decompose({12, 12, 4}, periodic, ranks, rank);
      const auto mine = neighbour_ranks(d, periodic);
      EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
      EXPECT_EQ(std::adjacent_find(mine.begin(), mine.end()), mine.end());
      for (const int other : mine) {
        EXPECT_NE(other, rank);
        const auto theirs =
            neighbour_ranks(decompose({12, 12, 4}, periodic, ranks, other), periodic);
        EXPECT_TRUE(std::binary_search(theirs.begin(), theirs.end(), rank))
            << rank << " lists " << other << " but not the other way round (" << ranks << " ranks)";
      }
    }
  }
  // Two blocks along a periodic axis are neighbours on both sides: listed once.
  const auto two = decompose({8, 1, 4}, {true, true, true}, 2, 0);
  EXPECT_EQ(neighbour_ranks(two, {true, true, true}), (std::vector<int>{1}));
}

TEST(Decomposition, TooManyRanksForTheLatticeIsAParameterError) {
  try {
    static_cast<void>(decompose({2, 1, 8}, {true, true, true}, 3, 0));
    FAIL() << "expected a ParameterError";
  } catch (const cortexflow::ParameterError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("number of MPI ranks = 3 is not allowed"), std::string::npos) << message;
    EXPECT_NE(message.find("px <= 2, py <= 1"), std::string::npos) << message;
  }
  EXPECT_THROW(static_cast<void>(decompose({4, 4, 4}, {true, true, true}, 17, 0)),
               cortexflow::ParameterError);
}

} // namespace
