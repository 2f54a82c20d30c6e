#include <gtest/gtest.h>

#include "mapfw/core/grid.hpp"
#include "mapfw/osm/downsample.hpp"
#include "mapfw/osm/tile_stats.hpp"

using namespace mapfw;
using namespace mapfw::osm;

namespace {
// Two 80 x 80 rooms joined only by a 1-cell corridor, plus an isolated 30 x 30 pocket.
Grid rooms_and_corridor() {
  std::vector<uint8_t> cells(256 * 256, 0);
  auto set = [&](int r0, int r1, int c0, int c1) {
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c) cells[r * 256 + c] = 1;
  };
  set(10, 90, 10, 90);      // room A
  set(150, 230, 150, 230);  // room B
  set(50, 51, 90, 190);     // corridor east from A ...
  set(50, 150, 189, 190);   // ... then south into B
  set(200, 230, 20, 50);    // pocket, not connected
  return Grid(256, 256, std::move(cells));
}
}  // namespace

TEST(OsmDownsample, LargestComponentSurvivesInOnePiece) {
  const Grid source = rooms_and_corridor();
  ASSERT_EQ(component_sizes(source).size(), 2u);
  const Grid small = downsample_connected(source, 60, 60);
  EXPECT_EQ(small.rows(), 60);
  EXPECT_EQ(small.cols(), 60);
  // One component: the 1-cell corridor is too thin to fill any block, yet the rooms stay joined.
  EXPECT_EQ(component_sizes(small).size(), 1u);
  const auto block = [](int src) { return src * 60 / 256; };
  EXPECT_TRUE(small.is_free(block(50), block(50)));    // room A
  EXPECT_TRUE(small.is_free(block(190), block(190)));  // room B
  EXPECT_FALSE(small.is_free(block(215), block(35)));  // the pocket is not part of the largest component
  // The rooms keep their size: blocks fully inside them are free.
  int inside_a = 0, free_a = 0;
  for (int r = block(10) + 1; r < block(90); ++r)
    for (int c = block(10) + 1; c < block(90); ++c) {
      ++inside_a;
      free_a += small.is_free(r, c);
    }
  EXPECT_EQ(free_a, inside_a);
}

TEST(OsmDownsample, KeepsAnAlreadyCoarseMapAsItIs) {
  std::vector<uint8_t> cells(60 * 60, 1);
  for (int r = 10; r < 50; ++r) cells[r * 60 + 30] = 0;  // a wall with both ends open
  const Grid source(60, 60, cells);
  const Grid same = downsample_connected(source, 60, 60);
  EXPECT_EQ(same.free_mask(), source.free_mask());
}

TEST(OsmDownsample, RejectsAnUpscale) {
  EXPECT_THROW(downsample_connected(Grid(4, 4, std::vector<uint8_t>(16, 1)), 8, 8), std::invalid_argument);
}
