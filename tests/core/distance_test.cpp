#include <gtest/gtest.h>

#include <thread>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/free_cells.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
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

// Both storage widths and the frontier compaction (queues far past 1024 cells),
// against the plain BFS on every cell, queried in an order that resumes the BFS often.
TEST(DistanceTable, NarrowAndWideStorageMatchFullBfs) {
  const Grid narrow_grid = generate_random_map({}, 3).grid;  // few free cells: 16-bit entries
  // A one-wide serpentine: free rows joined by one gap per wall row, at alternating ends.
  const int rows = 331, cols = 400;
  std::vector<uint8_t> free(rows * cols, 1);
  for (int r = 1; r < rows; r += 2)
    for (int c = 0; c < cols; ++c) free[r * cols + c] = c == ((r / 2) % 2 == 0 ? cols - 1 : 0);
  const Grid wide_grid(rows, cols, free);
  ASSERT_GE(wide_grid.free_count(), 0xFFFF);  // distances may not fit 16 bits
  for (const Grid* g : {&narrow_grid, &wide_grid}) {
    auto grid = std::make_shared<const Grid>(*g);
    CellId goal = 0;
    while (!grid->is_free(goal)) ++goal;
    DistanceTable table(grid, goal);
    EXPECT_EQ(table.bytes_per_cell(), g == &narrow_grid ? 2 : 4);
    const auto ref = full_bfs(*grid, goal);
    int longest = 0;
    for (CellId k = 0; k < grid->size(); ++k) {
      const CellId v = static_cast<CellId>((static_cast<int64_t>(k) * 7919) % grid->size());
      ASSERT_EQ(table.get(v), ref[v]) << v;
      if (ref[v] != kUnreachable) longest = std::max(longest, ref[v]);
    }
    if (g == &wide_grid) {
      EXPECT_GT(longest, 0xFFFF);  // the serpentine is longer than 16 bits
    }
  }
}

TEST(DistanceTable, UnreachableAndObstacles) {
  const Grid g = test::grid_of({"..#..", "..#.."});
  DistanceTable t(std::make_shared<const Grid>(g), g.id(0, 0));
  EXPECT_EQ(t.get(g.id(1, 1)), 2);
  EXPECT_EQ(t.get(g.id(0, 4)), kUnreachable);
  EXPECT_EQ(t.get(g.id(0, 2)), kUnreachable);
}

TEST(FreeCells, NumbersEveryFreeCellOnceWithItsNeighbours) {
  const Grid g = generate_random_map({.min_side = 30, .max_side = 40}, 7).grid;
  const FreeCells cells(g);
  ASSERT_EQ(cells.count(), g.free_count());
  std::vector<int> seen(cells.count(), 0);
  for (CellId v = 0; v < g.size(); ++v) {
    const int32_t d = cells.index(v);
    if (!g.is_free(v)) {
      EXPECT_EQ(d, -1) << v;
      continue;
    }
    ASSERT_GE(d, 0);
    ASSERT_LT(d, cells.count());
    ++seen[d];
    EXPECT_EQ(cells.cell(d), v);
    std::array<CellId, 4> nb;
    const int k = g.neighbors(v, nb);
    for (int j = 0; j < 4; ++j) EXPECT_EQ(cells.neighbors(d)[j], j < k ? cells.index(nb[j]) : cells.sentinel()) << v;
  }
  for (int s : seen) EXPECT_EQ(s, 1);
}

// A private cache with enough tables of a big map that its storage arena moves
// on to huge-page chunks. The BFSs are resumed round-robin, so a table writing
// outside its slice would show in a neighbour's distances.
TEST(DistanceCache, ManyTablesFromTheArenaMatchFullBfs) {
  const Grid g = generate_random_map({.min_side = 150, .max_side = 150}, 5).grid;
  DistanceCache cache(std::make_shared<const Grid>(g));
  const Instance inst = sample_instance(g, 250, 3);  // 250 tables of 31-40 KB: into the huge-page chunks (from 4 MiB on)
  std::vector<const DistanceTable*> tables;
  for (CellId goal : inst.goals) tables.push_back(&cache.table(goal));
  EXPECT_EQ(cache.tables(), inst.goals.size());
  for (int radius = 1; radius < 400; radius += 37) {
    for (size_t i = 0; i < tables.size(); ++i) {
      // Any cell: a query resumes that table's BFS up to the cell's distance.
      const CellId v = inst.starts[(i + static_cast<size_t>(radius)) % inst.starts.size()];
      tables[i]->get(v);
    }
  }
  for (size_t i = 0; i < tables.size(); ++i) {
    const auto ref = full_bfs(g, inst.goals[i]);
    for (CellId v = 0; v < g.size(); ++v) ASSERT_EQ(tables[i]->get(v), ref[v]) << "table " << i << " cell " << v;
  }
}

TEST(DistanceCache, SharedPerGridAndThreadSafe) {
  const MapSpec map = generate_random_map({}, 11);
  DistanceCaches caches;
  auto a = caches.of(map.grid);
  const Grid copy = map.grid;
  auto b = caches.of(copy);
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

// A DistanceCaches hands equal grids one cache while somebody holds it, other grids another, and
// a new one once nobody holds the old (its tables never outlive their episodes); another owner's
// DistanceCaches shares nothing with it.
TEST(DistanceCaches, OneCachePerMapWhileHeld) {
  const MapSpec map = generate_random_map({}, 11);
  const MapSpec other = generate_random_map({}, 12);
  DistanceCaches caches;
  auto a = caches.of(map.grid);
  EXPECT_NE(caches.of(other.grid).get(), a.get());
  CellId goal = 0;
  while (!map.grid.is_free(goal)) ++goal;
  a->table(goal).get(goal);
  EXPECT_EQ(caches.of(Grid(map.grid))->tables(), 1u);  // the same cache, its table included
  DistanceCaches elsewhere;
  EXPECT_NE(elsewhere.of(map.grid).get(), a.get());
  a.reset();
  auto fresh = caches.of(map.grid);
  EXPECT_EQ(fresh->tables(), 0u);  // not the dropped one's tables
}

}  // namespace
}  // namespace mapfw
