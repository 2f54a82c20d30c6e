#include <gtest/gtest.h>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/suite_maps.hpp"

namespace mapfw::eval {
namespace {

const std::string kShared = MAPFW_SHARED_DIR;

TEST(CropTiles, CutsCityMapIntoSixteenNamedTilesWithTheSourceCells) {
  const MapSpec berlin = load_maps(kShared + "/data/maps/movingai_street/Berlin_1_256.map").at(0);
  ASSERT_EQ(berlin.grid.rows(), 256);
  const auto tiles = crop_tiles(berlin, 64, 64);
  ASSERT_EQ(tiles.size(), 16u);
  EXPECT_EQ(tiles[0].name, "Berlin_1_256_00");
  EXPECT_EQ(tiles[15].name, "Berlin_1_256_15");
  // Tile k covers rows 64*(k/4).. and cols 64*(k%4)..: check tile 6 cell by cell.
  const Grid& t = tiles[6].grid;
  ASSERT_EQ(t.rows(), 64);
  ASSERT_EQ(t.cols(), 64);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) ASSERT_EQ(t.is_free(r, c), berlin.grid.is_free(64 + r, 128 + c)) << r << "," << c;
}

TEST(CropTiles, DropsPartialEdgeTilesAndRejectsTooSmallMaps) {
  MapSpec m;
  m.name = "m";
  m.grid = Grid::empty(10, 7);
  const auto tiles = crop_tiles(m, 4, 3);
  ASSERT_EQ(tiles.size(), 4u);  // 2 down x 2 across
  EXPECT_EQ(tiles[3].name, "m_03");
  EXPECT_EQ(tiles[3].grid.rows(), 4);
  EXPECT_EQ(tiles[3].grid.cols(), 3);
  EXPECT_THROW(crop_tiles(m, 11, 3), std::invalid_argument);
}

TEST(PickEvenly, SpreadsOverTheList) {
  std::vector<MapSpec> maps(10);
  for (int i = 0; i < 10; ++i) maps[i].name = std::to_string(i);
  const auto picked = pick_evenly(maps, 4);
  ASSERT_EQ(picked.size(), 4u);
  EXPECT_EQ(picked[0].name, "0");
  EXPECT_EQ(picked[1].name, "2");
  EXPECT_EQ(picked[2].name, "5");
  EXPECT_EQ(picked[3].name, "7");
  EXPECT_EQ(pick_evenly(maps, 0).size(), 10u);
  EXPECT_EQ(pick_evenly(maps, 20).size(), 10u);
}

TEST(SelectByName, AnchorsThePatternLikePogemaToolbox) {
  const auto maps = load_maps(kShared + "/data/maps/puzzles/maps.yaml");
  EXPECT_EQ(select_by_name(maps, "puzzle-0[0-4]", "t").size(), 5u);
  EXPECT_EQ(select_by_name(maps, "puzzle-0", "t").size(), 0u);  // anchored: no prefix match
  EXPECT_EQ(select_by_name(maps, "puzzle-.*", "t").size(), maps.size());
  EXPECT_THROW(select_by_name(maps, "puzzle-(", "t"), InputError);
  // Patterns that backtrack exponentially are refused before they run (a fuzz finding: a config
  // with map_name "m****..." kept std::regex busy for minutes); ordinary ones still match.
  for (const char* slow : {"m*****************************", "puzzle-(0*)*1", "(a+|b)+c", "((p)*)*", "p*?*", "p{1000001}",
                           "p{2,1001}", "p{1,x}", "p{3", "(p)\\3333333333333333333333"})
    EXPECT_THROW(select_by_name(maps, slow, "cfg.yaml"), InputError) << slow;
  EXPECT_THROW(select_by_name(maps, std::string(300, 'p'), "cfg.yaml"), InputError);
  EXPECT_EQ(select_by_name(maps, "puzzle-0[0-4]*?", "t").size(), 5u);
  EXPECT_EQ(select_by_name(maps, "(puzzle)-(0|1)[0-9]{1,2}", "t").size(), 16u);
  EXPECT_EQ(select_by_name(maps, "puzz\\w+-.+", "t").size(), maps.size());
}

TEST(LoadMapFolder, ReadsMatchingFilesSortedAndNamedByStem) {
  const auto maps = load_map_folder(kShared + "/data/maps/movingai_street");
  ASSERT_EQ(maps.size(), 3u);
  EXPECT_EQ(maps[0].name, "Berlin_1_256");
  EXPECT_EQ(maps[2].name, "Paris_1_256");
  EXPECT_EQ(load_map_folder(kShared + "/data/maps/movingai_street", "Paris.*").size(), 1u);
  EXPECT_THROW(load_map_folder(kShared + "/data/no-such-folder"), InputError);
}

}  // namespace
}  // namespace mapfw::eval
