#include <gtest/gtest.h>

#include "mapfw/osm/morphology.hpp"

using namespace mapfw::osm;

namespace {
Mask from_rows(std::vector<std::string> rows) {
  Mask m{static_cast<int>(rows.size()), static_cast<int>(rows[0].size()), {}};
  for (auto& row : rows)
    for (char ch : row) m.cells.push_back(ch == '.' ? 1 : 0);
  return m;
}
std::vector<std::string> to_rows(const Mask& m) {
  std::vector<std::string> out(m.rows, std::string(m.cols, '#'));
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (m.at(r, c)) out[r][c] = '.';
  return out;
}
}  // namespace

TEST(OsmMorphology, OpenFreeClosesSlitsNarrowerThanK) {
  Mask m = from_rows({
      "....#....",
      "....#....",
      ".........",
      "###.#####",
      "....##...",
      "....##...",
  });
  open_free(m, 2);
  // The 1-cell slits (row 3, and row 2 between the two obstacles) close; wider space stays.
  EXPECT_EQ(to_rows(m), (std::vector<std::string>{
                            "....#....",
                            "....#....",
                            "....#....",
                            "#########",
                            "....##...",
                            "....##...",
                        }));
}

TEST(OsmMorphology, OpenBlockedRemovesThinObstacles) {
  Mask m = from_rows({
      "......",
      ".#..##",
      "....##",
      "......",
  });
  open_blocked(m, 2);
  EXPECT_EQ(to_rows(m), (std::vector<std::string>{"......", "....##", "....##", "......"}));
}

TEST(OsmMorphology, SmallComponentsAwayFromTheBorderAreRemoved) {
  Mask m = from_rows({
      "#.......",
      "........",
      "..#.....",
      "......##",
      "......##",
  });
  remove_small_components(m, 0, 2);  // the single obstacle cell inside goes; border ones stay
  EXPECT_EQ(to_rows(m), (std::vector<std::string>{"#.......", "........", "........", "......##", "......##"}));
}

TEST(OsmMorphology, MajorityFilterSmoothsASpur) {
  Mask m = from_rows({
      ".....",
      ".....",
      "..#..",
      ".....",
      ".....",
  });
  majority_smooth(m, 1);
  EXPECT_EQ(to_rows(m), (std::vector<std::string>{".....", ".....", ".....", ".....", "....."}));
}
