#include <gtest/gtest.h>

#include <thread>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/generators.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

// Reference: a plain full BFS.
std::vector<int> full_bfs(const Grid& g, CellId goal) {
  std::vector<int> d(g.size(), kUnreachable);
  std::vector<CellId> q{goal};
  d[goal] = 0;
  for (size_t h = 0; h < q.size(); ++h) {
    std::array<CellId, 4> nb;
    const int k = g.neighbors(q[h], nb);
    for (int i = 0; i < k; ++i)
      if (d[nb[i]] == kUnreachable) {
        d[nb[i]] = d[q[h]] + 1;
        q.push_back(nb[i]);
      }
  }
  return d;
}

TEST(DistanceTable, LazyQueriesMatchFullBfs) {
  const MapSpec map = generate_maze({}, 5);
  auto grid = std::make_shared<const Grid>(map.grid);
  CellId goal = 0;
  while (!grid->is_free(goal)) ++goal;
  DistanceTable table(grid, goal);
  const auto ref = full_bfs(*grid, goal);
  EXPECT_EQ(table.get(goal), 0);
  EXPECT_LT(table.settled(), static_cast<size_t>(grid->size()));  // lazy: a query near the goal expands little
  for (CellId v = grid->size() - 1; v >= 0; --v) EXPECT_EQ(table.get(v), ref[v]) << v;
}

TEST(DistanceTable, UnreachableAndObstacles) {
  const Grid g = test::grid_of({"..#..", "..#.."});
  DistanceTable t(std::make_shared<const Grid>(g), g.id(0, 0));
  EXPECT_EQ(t.get(g.id(1, 1)), 2);
  EXPECT_EQ(t.get(g.id(0, 4)), kUnreachable);
  EXPECT_EQ(t.get(g.id(0, 2)), kUnreachable);
}

TEST(DistanceCache, SharedPerGridAndThreadSafe) {
  const MapSpec map = generate_random_map({}, 11);
  auto a = DistanceCache::for_grid(map.grid);
  const Grid copy = map.grid;
  auto b = DistanceCache::for_grid(copy);
  EXPECT_EQ(a.get(), b.get());
  CellId goal = 0;
  while (!map.grid.is_free(goal)) ++goal;
  const auto ref = full_bfs(map.grid, goal);
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const DistanceTable& table = a->table(goal);
      for (int k = 0; k < map.grid.size(); ++k) {
        const CellId v = (k * 7 + t * 13) % map.grid.size();
        if (table.get(v) != ref[v]) ++mismatches;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(a->tables(), 1u);
}

}  // namespace
}  // namespace mapfw
