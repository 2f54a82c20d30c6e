#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"

namespace mapfw {
namespace {

TEST(Generators, DeterministicBySeedAndShapedLikeTheBenchmark) {
  for (const auto& family : generator_families()) {
    const auto a = generate_family(family, 4, 10), b = generate_family(family, 4, 10);
    ASSERT_EQ(a.size(), b.size()) << family;
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].grid.hash(), b[i].grid.hash()) << family;
  }
  double walls = 0;
  const auto mazes = generate_family("mazes", 64, 0);
  for (const auto& m : mazes) {
    EXPECT_TRUE(m.grid.rows() == 17 || m.grid.rows() == 19 || m.grid.rows() == 21) << m.grid.rows();
    walls += 1.0 - static_cast<double>(m.grid.free_count()) / m.grid.size();
  }
  EXPECT_NEAR(walls / mazes.size(), 0.30, 0.06);  // the published 02-mazes average 0.297
  for (const auto& m : generate_family("random", 32, 0)) {
    EXPECT_GE(m.grid.rows(), 17);
    EXPECT_LE(m.grid.cols(), 21);
    const double density = 1.0 - static_cast<double>(m.grid.free_count()) / m.grid.size();
    EXPECT_GE(density, 0.09);
    EXPECT_LE(density, 0.31);
  }
  EXPECT_THROW(generate_family("nope", 1, 0), std::invalid_argument);
}

TEST(Generators, WarehouseMatchesWfiWarehouseLayout) {
  const MapSpec w = generate_warehouse({}, 0);
  EXPECT_EQ(w.grid.rows(), 33);
  EXPECT_EQ(w.grid.cols(), 46);
  EXPECT_EQ(w.start_pool.size(), 192u);
  EXPECT_EQ(w.target_pool.size(), 480u);
  EXPECT_EQ(w.grid.size() - w.grid.free_count(), 240);
  const std::string shared = std::string(MAPFW_SHARED_DIR) + "/data/maps/warehouse/maps.yaml";
  if (std::FILE* f = std::fopen(shared.c_str(), "r")) {
    std::fclose(f);
    const auto published = read_maps_yaml(shared);
    EXPECT_EQ(to_pogema_ascii(w), to_pogema_ascii(published[0]));  // identical layout, pools included
  }
}

TEST(Generators, PuzzlesAreConnected5x5) {
  for (const auto& p : generate_family("puzzles", 16, 0)) {
    EXPECT_EQ(p.grid.rows(), 5);
    int label = -1;
    for (CellId v = 0; v < p.grid.size(); ++v)
      if (p.grid.is_free(v)) {
        if (label < 0) label = p.grid.component(v);
        EXPECT_EQ(p.grid.component(v), label) << p.name;
      }
  }
}

}  // namespace
}  // namespace mapfw
