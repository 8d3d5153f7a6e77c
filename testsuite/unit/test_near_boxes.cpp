// The binned search for near bounding boxes (geometry/near_boxes.hpp) finds exactly the pairs a
// loop over all pairs finds, in periodic, closed and mixed boxes, with small and large cells.

#include "geometry/near_boxes.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using namespace cortexflow;

std::vector<double> random_boxes(std::size_t n, const geometry::Vector3& lengths, double largest,
                                 unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> boxes;
  for (std::size_t c = 0; c < n; ++c) {
    for (int axis = 0; axis < 3; ++axis) {
      // Centres anywhere in the box (and a little beyond it: unwrapped cells), extents up to
      // `largest`.
      const double centre = (1.2 * unit(rng) - 0.1) * lengths[axis];
      const double half = 0.5 * largest * unit(rng);
      boxes.push_back(centre - half);
      boxes.push_back(centre + half);
    }
  }
  return boxes;
}

std::vector<std::array<std::size_t, 2>> all_pairs(const std::vector<double>& boxes,
                                                  const geometry::Box& box, double distance) {
  std::vector<std::array<std::size_t, 2>> pairs;
  const std::size_t n = boxes.size() / 6;
  for (std::size_t c = 0; c < n; ++c) {
    for (std::size_t d = c + 1; d < n; ++d) {
      if (geometry::boxes_near(boxes, c, d, box, distance)) {
        pairs.push_back({c, d});
      }
    }
  }
  return pairs;
}

TEST(NearBoxes, TheBinnedSearchFindsThePairsOfTheLoopOverAllPairs) {
  const geometry::Vector3 lengths(60.0, 30.0, 45.0);
  unsigned seed = 1;
  for (const auto& periodic :
       {std::array<bool, 3>{true, true, true}, std::array<bool, 3>{false, false, false},
        std::array<bool, 3>{true, false, true}}) {
    const geometry::Box box(lengths, periodic);
    // Small cells (many bins), cells as large as a third of the box (two or three bins), and
    // cells larger than the box (one bin).
    for (const double largest : {4.0, 12.0, 80.0}) {
      for (const double distance : {0.0, 1.5}) {
        const auto boxes = random_boxes(300, lengths, largest, seed++);
        const auto expected = all_pairs(boxes, box, distance);
        EXPECT_EQ(geometry::near_box_pairs(boxes, box, distance), expected)
            << "largest " << largest << ", distance " << distance;
        EXPECT_FALSE(expected.empty());
      }
    }
  }
}

TEST(NearBoxes, BadInputIsRefused) {
  const geometry::Box box(geometry::Vector3(10.0, 10.0, 10.0), {true, true, true});
  EXPECT_THROW((void)geometry::near_box_pairs(std::vector<double>(7, 0.0), box, 1.0),
               ParameterError);
  EXPECT_THROW((void)geometry::near_box_pairs(std::vector<double>(12, 0.0), box, -1.0),
               ParameterError);
  EXPECT_TRUE(geometry::near_box_pairs(std::vector<double>(6, 0.0), box, 1.0).empty());
}

} // namespace
