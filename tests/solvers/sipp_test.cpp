// The LNS refiner's single-agent planners (SIPP over Reservations, and the
// layered planner of small maps) against a
// brute-force breadth-first search over the time-expanded graph: the same
// earliest arrival after which the agent can rest on its goal for good, and a
// path that respects every reservation.
#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/rng.hpp"
#include "layered_planner.hpp"
#include "reservations.hpp"
#include "sipp.hpp"

namespace mapfw::solvers::lns {
namespace {

// Random walks that never collide with the paths kept before them, each ending
// on a cell nobody passes afterwards (it parks there).
std::vector<Path> random_traffic(const Grid& grid, const Adjacency& adj, int agents, int length, Rng& rng,
                                 Reservations& res) {
  std::vector<Path> kept;
  std::vector<CellId> free_cells;
  for (CellId v = 0; v < grid.size(); ++v) {
    if (grid.is_free(v)) free_cells.push_back(v);
  }
  for (int a = 0; a < agents; ++a) {
    CellId v = free_cells[rng.below(free_cells.size())];
    if (res.agent_at(0, v) >= 0) continue;
    Path p{v};
    for (int t = 0; t < length; ++t) {
      std::vector<CellId> options;
      for (const CellId* u = adj.begin(v); u != adj.end(v); ++u) {
        if (res.move_allowed(t, v, *u)) options.push_back(*u);
      }
      if (res.move_allowed(t, v, v)) options.push_back(v);
      if (options.empty()) break;
      v = options[rng.below(options.size())];
      p.push_back(v);
    }
    // Parking needs the last cell to stay free from the path's end on.
    while (p.size() > 1 && res.free_forever_from(p.back()) > static_cast<int>(p.size()) - 1) p.pop_back();
    if (res.free_forever_from(p.back()) > static_cast<int>(p.size()) - 1) continue;
    res.add(static_cast<int>(kept.size()) + 1, p);
    kept.push_back(p);
  }
  return kept;
}

// Earliest t with the goal reached at t and never used by anyone from t on.
int brute_force_arrival(const Grid& grid, const Adjacency& adj, const Reservations& res, CellId start, CellId goal,
                        int max_t) {
  const int earliest = res.free_forever_from(goal);
  std::vector<uint8_t> now(grid.size(), 0), next(grid.size(), 0);
  if (res.agent_at(0, start) >= 0) return -1;
  now[start] = 1;
  for (int t = 0; t <= max_t; ++t) {
    if (now[goal] && t >= earliest) return t;
    std::fill(next.begin(), next.end(), 0);
    for (CellId v = 0; v < grid.size(); ++v) {
      if (!now[v]) continue;
      if (res.move_allowed(t, v, v)) next[v] = 1;
      for (const CellId* u = adj.begin(v); u != adj.end(v); ++u) {
        if (res.move_allowed(t, v, *u)) next[*u] = 1;
      }
    }
    now.swap(next);
  }
  return -1;
}

// A returned path starts and ends right, moves to neighbours only, respects
// every reservation and rests on the goal once nobody passes it any more.
void expect_fits(const Grid& grid, const Reservations& res, const Path& path, CellId start, CellId goal) {
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  EXPECT_GE(static_cast<int>(path.size()) - 1, res.free_forever_from(goal));
  for (size_t t = 0; t + 1 < path.size(); ++t) {
    EXPECT_TRUE(path[t] == path[t + 1] || grid.action_between(path[t], path[t + 1]) > 0) << "not adjacent at " << t;
    EXPECT_TRUE(res.move_allowed(static_cast<int>(t), path[t], path[t + 1])) << "conflict at " << t;
  }
}

// Both planners (SIPP, and the layered one of small maps) against the brute
// force, on random maps (1-2 words per layer), on a wide corridor map
// (70 columns: moves north/south shift a layer by more than a word) and on
// maps of the training distribution's size and a bit more (17-24 a side, 5-9
// words: the narrow-map step's carries between inner words).
TEST(SafeIntervalPlanner, MatchesBruteForceEarliestArrival) {
  int solved = 0;
  for (uint64_t seed = 0; seed < 76; ++seed) {
    RandomMapParams params;
    params.min_side = seed < 66 ? 6 : 17;
    params.max_side = seed < 66 ? 10 : 24;
    const Grid grid = seed < 60 || seed >= 66 ? generate_random_map(params, seed).grid : Grid::empty(3 + seed % 3, 70);
    const Adjacency adj(grid);
    Rng rng(seed * 7 + 1);
    Reservations res(grid);
    ASSERT_TRUE(res.layered());
    // Walks of 30 to 150 steps: reservations over more than one 64-step word.
    const std::vector<Path> traffic =
        random_traffic(grid, adj, 6 + static_cast<int>(seed % 10), 30 + 60 * static_cast<int>(seed % 3), rng, res);
    std::vector<CellId> free_cells;
    for (CellId v = 0; v < grid.size(); ++v) {
      if (grid.is_free(v)) free_cells.push_back(v);
    }
    for (int q = 0; q < 5; ++q) {
      const CellId start = free_cells[rng.below(free_cells.size())];
      const CellId goal = free_cells[rng.below(free_cells.size())];
      if (grid.component(start) != grid.component(goal)) continue;
      const Instance inst{{start}, {goal}};
      const AgentDistances dist(grid, inst);
      SafeIntervalPlanner planner(adj, grid.size());
      LayeredPlanner layered(grid);
      const int expected = brute_force_arrival(grid, adj, res, start, goal, 400);
      const Path path = planner.plan(0, start, goal, dist, res, 400, 1'000'000);
      ASSERT_EQ(path.empty() ? -1 : static_cast<int>(path.size()) - 1, expected) << "seed " << seed << " query " << q;
      const Path by_layers = layered.plan(0, start, goal, dist, res, 400);
      ASSERT_EQ(by_layers.empty() ? -1 : static_cast<int>(by_layers.size()) - 1, expected)
          << "layered, seed " << seed << " query " << q;
      if (path.empty()) continue;
      ++solved;
      expect_fits(grid, res, path, start, goal);
      expect_fits(grid, res, by_layers, start, goal);
      // The bound: one step less finds nothing.
      EXPECT_TRUE(layered.plan(0, start, goal, dist, res, expected - 1).empty());
    }
    // Taking the traffic away again leaves the time-major copy empty.
    for (size_t a = 0; a < traffic.size(); ++a) res.remove(static_cast<int>(a) + 1, traffic[a]);
    for (int t = 0; t <= res.horizon(); ++t) {
      for (int plane = 0; plane <= Reservations::kNorth; ++plane) {
        for (int w = 0; w < res.layer_words(); ++w) ASSERT_EQ(res.layer(t, plane)[w], 0u) << "t " << t << " plane " << plane;
      }
    }
  }
  EXPECT_GT(solved, 175);  // most queries have an answer; the comparison covers both kinds
}

TEST(SafeIntervalPlanner, BoundAndBudgetGiveUp) {
  const Grid grid = Grid::empty(1, 12);
  const Adjacency adj(grid);
  Reservations res(grid);
  const Instance inst{{grid.id(0, 0)}, {grid.id(0, 11)}};
  const AgentDistances dist(grid, inst);
  SafeIntervalPlanner planner(adj, grid.size());
  EXPECT_EQ(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 11, 1000).size(), 12u);
  EXPECT_TRUE(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 10, 1000).empty());  // arrival 11 > 10
  EXPECT_TRUE(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 11, 3).empty());     // too few expansions
  // Someone parked on the goal: never.
  res.add(1, Path{grid.id(0, 11)});
  EXPECT_TRUE(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 100, 1000).empty());
}

// A search longer than the deadline's check interval stops when the deadline has
// passed and says so; without the deadline the same query runs to its end.
TEST(SafeIntervalPlanner, ExpiredDeadlineStopsTheSearch) {
  const Grid grid = Grid::empty(40, 40);
  const Adjacency adj(grid);
  Reservations res(grid);
  // The goal's two neighbours are parked on: unreachable, found out only after
  // the search has swept the whole map (about 1,600 states).
  res.add(1, Path{grid.id(39, 38)});
  res.add(2, Path{grid.id(38, 39)});
  const Instance inst{{grid.id(0, 0)}, {grid.id(39, 39)}};
  const AgentDistances dist(grid, inst);
  SafeIntervalPlanner planner(adj, grid.size());
  const Deadline expired(0.0);
  ASSERT_TRUE(expired.expired());
  EXPECT_TRUE(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 1000, 1'000'000, &expired).empty());
  EXPECT_TRUE(planner.timed_out());
  EXPECT_EQ(planner.last_expansions(), SafeIntervalPlanner::kDeadlineEvery);
  EXPECT_TRUE(planner.plan(0, inst.starts[0], inst.goals[0], dist, res, 1000, 1'000'000).empty());
  EXPECT_FALSE(planner.timed_out());
  EXPECT_GT(planner.last_expansions(), 1500);
}

}  // namespace
}  // namespace mapfw::solvers::lns
