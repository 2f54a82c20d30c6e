// Properties of the simulator over many random joint actions on random maps.
#include <gtest/gtest.h>

#include <unordered_set>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"

namespace mapfw {
namespace {

TEST(SimulatorProperties, NoSharedCellsNoSwapsAllWaitIsIdentity) {
  Rng rng(42);
  long moves = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const MapSpec map = generate_random_map({}, seed);
    const int agents = 8 + static_cast<int>(seed % 5) * 12;
    const Instance inst = sample_instance(map.grid, agents, seed);
    Simulator sim(map.grid, inst, {OnTarget::Nothing, 200});
    std::vector<Action> actions(agents);
    for (int step = 0; step < 100 && !sim.done(); ++step) {
      const auto before = sim.positions();
      const bool all_wait = step % 10 == 9;
      for (auto& a : actions) a = all_wait ? kWait : static_cast<Action>(rng.below(kNumActions));
      const auto executed = sim.step(actions);
      const auto& after = sim.positions();
      std::unordered_set<CellId> cells(after.begin(), after.end());
      ASSERT_EQ(cells.size(), after.size()) << "two agents share a cell (seed " << seed << ", step " << step << ")";
      for (int i = 0; i < agents; ++i) {
        ASSERT_TRUE(map.grid.is_free(after[i]));
        ASSERT_EQ(map.grid.move(before[i], executed[i]), after[i]) << "executed action does not match the move";
        if (executed[i] != kWait) {
          ++moves;
          ASSERT_EQ(executed[i], actions[i]) << "an executed move must be the chosen one";
        }
        for (int j = i + 1; j < agents; ++j)
          ASSERT_FALSE(after[i] == before[j] && after[j] == before[i] && before[i] != before[j]) << "swap of " << i << " and " << j;
      }
      // Braced: a gtest assertion expands to an if/else of its own.
      if (all_wait) {
        ASSERT_EQ(before, after);
      }
    }
  }
  EXPECT_GT(moves, 10000);  // the random actions really moved agents
}

}  // namespace
}  // namespace mapfw

#include "pogema_reference.hpp"

namespace mapfw {
namespace {

TEST(SimulatorProperties, AgreesWithLiteralPogemaProcedure) {
  Rng rng(7);
  int steps = 0;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    // Dense crowds on small maps make contests, cascades and rotations common.
    const MapSpec map = generate_random_map({.min_side = 6, .max_side = 10, .min_density = 0.0, .max_density = 0.2}, seed);
    const int agents = seed % 2 ? map.grid.free_count() / 2 - 1 : map.grid.free_count() / 5;
    const Instance inst = sample_instance(map.grid, agents, seed);
    Simulator sim(map.grid, inst, {OnTarget::Nothing, 1000});
    std::vector<Action> actions(inst.size());
    for (int step = 0; step < 50 && !sim.done(); ++step, ++steps) {
      for (auto& a : actions) a = static_cast<Action>(rng.below(kNumActions));
      const auto expected = test::pogema_soft_step(map.grid, sim.positions(), actions);
      sim.step(actions);
      ASSERT_EQ(sim.positions(), expected) << "seed " << seed << " step " << step;
    }
  }
  EXPECT_GT(steps, 2000);
}

}  // namespace
}  // namespace mapfw
