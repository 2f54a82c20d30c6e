#include <gtest/gtest.h>

#include <set>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

TEST(Instance, SampledInstancesHaveThePogemaProperties) {
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const MapSpec map = generate_random_map({.min_side = 17, .max_side = 21, .min_density = 0.3, .max_density = 0.45}, seed);
    const Instance big = sample_instance(map.grid, 48, seed);
    ASSERT_EQ(big.size(), 48);
    EXPECT_NO_THROW(check_instance(map.grid, big, "sampled"));
    std::set<CellId> starts(big.starts.begin(), big.starts.end()), goals(big.goals.begin(), big.goals.end());
    for (CellId s : big.starts) EXPECT_EQ(goals.count(s), 0u) << "a start equals a goal";
    for (int k : {1, 8, 16, 32}) {
      const Instance small = sample_instance(map.grid, k, seed);
      EXPECT_TRUE(std::equal(small.starts.begin(), small.starts.end(), big.starts.begin())) << "not nested, k=" << k;
      EXPECT_TRUE(std::equal(small.goals.begin(), small.goals.end(), big.goals.begin())) << "not nested, k=" << k;
    }
  }
}

TEST(Instance, SameComponentOnDisconnectedMap) {
  const Grid g = test::grid_of({"..#..", "..#..", "..#.."});
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Instance inst = sample_instance(g, 6, seed);
    for (int i = 0; i < inst.size(); ++i) EXPECT_EQ(g.component(inst.starts[i]), g.component(inst.goals[i]));
  }
  EXPECT_THROW(sample_instance(g, 7, 0), std::invalid_argument);  // 12 free cells hold at most 6 pairs
}

TEST(Instance, PoolsAndFixedLetters) {
  const MapSpec pools = parse_pogema_ascii("@@!$$\n#.!.#", "p", "test");
  ASSERT_TRUE(pools.has_pools);
  const Instance inst = make_instance(pools, 3, 7);
  for (CellId s : inst.starts) EXPECT_NE(std::find(pools.start_pool.begin(), pools.start_pool.end(), s), pools.start_pool.end());
  for (CellId g : inst.goals) EXPECT_NE(std::find(pools.target_pool.begin(), pools.target_pool.end(), g), pools.target_pool.end());
  const MapSpec fixed = parse_pogema_ascii("a.B\nb.A", "f", "test");
  const Instance f = make_instance(fixed, 2, 0);
  EXPECT_EQ(f.starts, (std::vector<CellId>{0, 3}));
  EXPECT_EQ(f.goals, (std::vector<CellId>{5, 2}));
}

TEST(Instance, ScenErrorsNameFileAndRow) {
  const Grid g = test::grid_of({"...", ".#.", "..."});
  std::vector<ScenEntry> scen = {{0, "m.map", 3, 3, {0, 0}, {2, 2}, 4}, {0, "m.map", 3, 3, {1, 1}, {0, 2}, 2}};
  try {
    instance_from_scen(g, scen, 2, "bad.scen");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.scen");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("not a free cell"), std::string::npos);
  }
  EXPECT_THROW(instance_from_scen(g, scen, 3, "bad.scen"), InputError);
}

}  // namespace
}  // namespace mapfw
