// MovingAI warehouse maps: the generator reproduces both shipped maps byte for byte (written with MovingAI's
// `T`), and its layout holds for a size not shipped (lacam3's 10,000-agent map).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "mapfw/core/map_io.hpp"
#include "mapfw/core/movingai_warehouse.hpp"

namespace mapfw {
namespace {

std::string shipped(const std::string& name) {
  std::ifstream in(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/" + name + ".map", std::ios::binary);
  EXPECT_TRUE(in) << name;
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(MovingAIWarehouse, ReproducesBothShippedMapsByteForByte) {
  for (const MovingAIWarehouseParams p : {MovingAIWarehouseParams{10, 20, 10, 2, 1}, MovingAIWarehouseParams{20, 40, 10, 2, 1}}) {
    const std::string name = movingai_warehouse_name(p);
    SCOPED_TRACE(name);
    std::ostringstream out;
    write_movingai_map(generate_movingai_warehouse(p), out, 'T');
    const std::string expected = shipped(name);
    ASSERT_FALSE(expected.empty());
    EXPECT_TRUE(out.str() == expected) << "generated " << out.str().size() << " bytes, shipped " << expected.size();
  }
}

TEST(MovingAIWarehouse, LayoutOfAnUnshippedSize) {
  // warehouse-20-40-10-2-2: margin 50, 20 blocks of 10 with 2-wide corridors, 40 rows of height 2.
  const Grid g = generate_movingai_warehouse({20, 40, 10, 2, 2});
  EXPECT_EQ(movingai_warehouse_name({20, 40, 10, 2, 2}), "warehouse-20-40-10-2-2");
  EXPECT_EQ(g.rows(), 1 + 40 * 2 + 41 * 2 + 1);
  EXPECT_EQ(g.cols(), 1 + 50 + 20 * 10 + 19 * 2 + 50 + 1);
  EXPECT_EQ(g.free_count(), (g.rows() - 2) * (g.cols() - 2) - 20 * 40 * 10 * 2);
  for (int c = 0; c < g.cols(); ++c) EXPECT_FALSE(g.is_free(0, c) || g.is_free(g.rows() - 1, c));
  EXPECT_TRUE(g.is_free(1 + 2 - 1, 1 + 50));      // the corridor above the first block
  EXPECT_FALSE(g.is_free(1 + 2, 1 + 50));         // the first block's top-left cell
  EXPECT_FALSE(g.is_free(1 + 2 + 1, 1 + 50 + 9)); // its bottom-right cell
  EXPECT_TRUE(g.is_free(1 + 2, 1 + 50 + 10));     // the corridor right of it
  EXPECT_TRUE(g.is_free(1 + 2, 1 + 50 + 11));
  EXPECT_FALSE(g.is_free(1 + 2, 1 + 50 + 12));    // the next block
  // Everything free is one component (every shelf row has corridors above and below it).
  int elsewhere = 0;
  for (int v = 0; v < g.size(); ++v) elsewhere += g.is_free(v) && g.component(v) != g.component(g.id(1, 1));
  EXPECT_EQ(elsewhere, 0);
}

TEST(MovingAIWarehouse, RefusesNumbersBelowOneAndHugeMaps) {
  EXPECT_THROW(generate_movingai_warehouse({0, 20, 10, 2, 1}), std::invalid_argument);
  EXPECT_THROW(generate_movingai_warehouse({10, 20, 10, 2, -1}), std::invalid_argument);
  EXPECT_THROW(generate_movingai_warehouse({100000, 100000, 10, 2, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace mapfw
