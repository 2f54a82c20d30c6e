// LaCAM*: optimality on tiny instances (against brute force), completeness,
// determinism, budget, threads. The validator runs on every plan.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <utility>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "solver_test_util.hpp"

namespace mapfw::solvers {
namespace {

using test::ascii_grid;
using test::expect_valid;
using test::make_inst;

SolveOptions generous(Objective objective = Objective::SumOfLoss) {
  SolveOptions opt;
  opt.time_limit_ms = 20000;  // only a safety net: these searches exhaust in milliseconds
  opt.objective = objective;
  return opt;
}

TEST(Lacam, CorridorSingleAgent) {
  const Grid g = ascii_grid(".....");
  const Instance inst = make_inst(g, {{{0, 0}, {0, 4}}});
  const SolveResult r = solve_lacam(g, inst, generous());
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
  EXPECT_TRUE(r.optimal);
  EXPECT_EQ(r.cost.soc, 4);
}

TEST(Lacam, SwapInTJunctionIsOptimal) {
  // One agent ducks into the pocket: 4 + 3 steps is the optimum.
  const Grid g = ascii_grid("#.#\n...");
  const Instance inst = make_inst(g, {{{1, 0}, {1, 2}}, {{1, 2}, {1, 0}}});
  const SolveResult r = solve_lacam(g, inst, generous(Objective::SumOfCosts));
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
  EXPECT_TRUE(r.optimal);
  EXPECT_EQ(r.cost.soc, 7);
  EXPECT_EQ(r.cost.sum_of_loss, 7);
}

TEST(Lacam, RingRotation) {
  // 3x3 with a blocked centre: eight agents each move one cell clockwise,
  // which needs a simultaneous rotation (allowed: no vertex or swap conflict).
  const Grid g = ascii_grid("...\n.#.\n...");
  const std::vector<Cell> ring = {{0, 0}, {0, 1}, {0, 2}, {1, 2}, {2, 2}, {2, 1}, {2, 0}, {1, 0}};
  std::vector<std::pair<Cell, Cell>> agents;
  for (size_t k = 0; k < ring.size(); ++k) agents.push_back({ring[k], ring[(k + 1) % ring.size()]});
  const Instance inst = make_inst(g, agents);
  const SolveResult r = solve_lacam(g, inst, generous(Objective::SumOfCosts));
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
  EXPECT_EQ(r.cost.soc, 8);
  EXPECT_EQ(r.cost.makespan, 1);
}

TEST(Lacam, MatchesBruteForceOptimumOnTinyMaps) {
  // Bottlenecks and corridors where agents must give way to each other.
  const std::vector<std::string> maps = {
      "....\n.##.\n....",         // a ring around a block
      "##.##\n.....\n##.##",      // a cross
      "..#..\n.....\n..#..",      // two rooms with two doors
      "...\n.#.\n.#.\n...",
  };
  int checked = 0;
  for (size_t m = 0; m < maps.size(); ++m) {
    const Grid g = ascii_grid(maps[m]);
    for (uint64_t seed = 0; seed < 4; ++seed) {
      const Instance inst = sample_instance(g, 3, seed * 7 + m);
      const long optimum = test::brute_force_sum_of_loss(g, inst);
      SolveOptions opt = generous();
      opt.seed = seed;
      const SolveResult r = solve_lacam(g, inst, opt);
      expect_valid(g, inst, r);
      if (optimum < 0) {
        EXPECT_EQ(r.status, "no solution") << "map " << m << " seed " << seed;
        continue;
      }
      ASSERT_TRUE(r.solved()) << "map " << m << " seed " << seed;
      EXPECT_TRUE(r.optimal);
      EXPECT_EQ(r.cost.sum_of_loss, optimum) << "map " << m << " seed " << seed;
      ++checked;
    }
  }
  EXPECT_GE(checked, 8);
}

TEST(Lacam, UnsolvableCasesEndWithNoSolution) {
  const std::string two_by_one = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/2x1.map";
  const Grid g2 = read_movingai_map(two_by_one);
  ASSERT_EQ(g2.free_count(), 2);
  std::vector<CellId> free;
  for (CellId v = 0; v < g2.size(); ++v)
    if (g2.is_free(v)) free.push_back(v);
  const Instance swap2{{free[0], free[1]}, {free[1], free[0]}};
  const SolveResult r2 = solve_lacam(g2, swap2, generous());
  EXPECT_EQ(r2.status, "no solution");
  EXPECT_FALSE(r2.solved());

  // A dead-end corridor of three cells: the order of two agents cannot change.
  const Grid g3 = ascii_grid("...");
  const Instance swap3 = make_inst(g3, {{{0, 0}, {0, 2}}, {{0, 2}, {0, 0}}});
  const SolveResult r3 = solve_lacam(g3, swap3, generous());
  EXPECT_EQ(r3.status, "no solution");
}

TEST(Lacam, DeterministicWithOneThread) {
  const Grid g = generate_random_map({}, 4).grid;
  const Instance inst = sample_instance(g, 32, 4);
  SolveOptions opt;
  opt.time_limit_ms = 60000;
  opt.max_iterations = 3000;  // reproducible anytime run: a fixed amount of search
  opt.seed = 9;
  const SolveResult a = solve_lacam(g, inst, opt);
  const SolveResult b = solve_lacam(g, inst, opt);
  ASSERT_TRUE(a.solved());
  expect_valid(g, inst, a);
  EXPECT_EQ(a.solution, b.solution);
  EXPECT_EQ(a.iterations, b.iterations);
  opt.anytime = false;
  const SolveResult c = solve_lacam(g, inst, opt);
  const SolveResult d = solve_lacam(g, inst, opt);
  ASSERT_TRUE(c.solved());
  EXPECT_EQ(c.solution, d.solution);
  EXPECT_LE(a.cost.sum_of_loss, c.cost.sum_of_loss);  // refinement never makes it worse
}

// The search statistics come back with the result: one entry per worker whose
// iterations add up to the result's, and the best plan's improvements, the first
// at the first solution's time, each better than the one before, the last the plan returned.
TEST(Lacam, ReturnsItsSearchStatistics) {
  const Grid g = generate_random_map({}, 4).grid;
  const Instance inst = sample_instance(g, 32, 4);
  SolveOptions opt;
  opt.time_limit_ms = 60000;
  opt.max_iterations = 3000;
  opt.seed = 9;
  const SolveResult r = solve_lacam(g, inst, opt);
  ASSERT_TRUE(r.solved());
  ASSERT_EQ(r.stats.workers.size(), 1u);
  const WorkerStats& w = r.stats.workers[0];
  EXPECT_EQ(w.iterations, r.iterations);
  EXPECT_GT(w.refiner.rounds, 0);  // an anytime run refines its plan
  EXPECT_GE(w.refiner.rounds, w.refiner.accepted);
  EXPECT_GE(w.refiner.accepted, w.refiner.improved);
  EXPECT_FALSE(w.kind_weights.empty());
  ASSERT_FALSE(r.stats.improvements.empty());
  EXPECT_TRUE(r.stats.improvements.front().from_search);  // the first plan is a search's
  EXPECT_DOUBLE_EQ(r.stats.improvements.front().at_ms, r.time_first_ms);
  for (size_t k = 1; k < r.stats.improvements.size(); ++k)
    EXPECT_LT(r.stats.improvements[k].value, r.stats.improvements[k - 1].value) << k;
  EXPECT_EQ(r.stats.improvements.back().value, r.cost.soc);

  opt.threads = 2;
  opt.max_iterations = 0;
  opt.time_limit_ms = 200;
  const SolveResult two = solve_lacam(g, inst, opt);
  ASSERT_TRUE(two.solved());
  ASSERT_EQ(two.stats.workers.size(), 2u);
  EXPECT_EQ(two.stats.workers[0].iterations + two.stats.workers[1].iterations, two.iterations);
  EXPECT_TRUE(solve_pibt(g, inst, SolveOptions{}).stats.workers.empty());
}

TEST(Lacam, BudgetIsHonoured) {
  // A dense instance that the anytime search cannot finish: it must return
  // once its 50 ms budget is spent, and promptly. The budget runs on a clock
  // the test drives (each reading moves it on by 10 us), so the check is the
  // same on an idle and on a loaded machine; the search reads the clock every
  // iteration, so stopping within 100 readings of the limit means the run
  // ends about as soon as the budget does.
  const Grid g = read_movingai_map(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/random-32-32-20.map");
  const Instance inst = sample_instance(g, 200, 1);
  std::atomic<long> readings{0};
  SolveOptions opt;
  opt.time_limit_ms = 50;
  opt.clock = [&readings] {
    const long n = readings.fetch_add(1);
    // A run that went on far past its budget: fail the test instead of hanging it.
    if (n > 100000) throw std::runtime_error("the search carried on long past its budget");
    return 0.01 * static_cast<double>(n);
  };
  SolveResult r;
  ASSERT_NO_THROW(r = solve_lacam(g, inst, opt));
  expect_valid(g, inst, r);
  EXPECT_GE(readings.load(), 5000) << "the budget ran on another clock than the one given";
  EXPECT_GE(r.time_total_ms, 50.0);
  EXPECT_LT(r.time_total_ms, 50.0 + 1.0);
  EXPECT_FALSE(r.optimal);
}

TEST(Lacam, StopsOnceThePlanMeetsTheLowerBound) {
  // Agents whose shortest paths never meet: the first plan costs Σ dist, no
  // budget can improve it, so the run ends long before its 60 s. The budget
  // runs on a clock the test drives (each reading moves it on by 10 us, as in
  // BudgetIsHonoured), so "long before" is counted in readings, not timed.
  const Grid g = ascii_grid("......\n######\n......\n######\n......");
  const Instance inst = make_inst(g, {{{0, 0}, {0, 5}}, {{2, 5}, {2, 0}}, {{4, 1}, {4, 3}}});
  for (int threads : {1, 2}) {
    std::atomic<long> readings{0};
    SolveOptions opt;
    opt.time_limit_ms = 60000;
    opt.threads = threads;
    opt.clock = [&readings] { return 0.01 * static_cast<double>(readings.fetch_add(1)); };
    const SolveResult r = solve_lacam(g, inst, opt);
    expect_valid(g, inst, r);
    ASSERT_TRUE(r.solved());
    EXPECT_EQ(r.cost.soc, r.soc_lb);
    EXPECT_TRUE(r.optimal);
    EXPECT_GT(readings.load(), 0) << "the budget ran on another clock than the one given";
    // Half the budget on the driven clock is 3,000,000 readings; a run that
    // stops at the bound takes a handful.
    EXPECT_LT(r.time_total_ms, 30000.0) << threads << " thread(s)";
  }
}

TEST(Lacam, TwoThreadsSolveAndShare) {
  const Grid g = generate_maze({}, 2).grid;
  const Instance inst = sample_instance(g, 24, 2);
  SolveOptions opt;
  opt.time_limit_ms = 300;
  opt.threads = 2;
  const SolveResult r = solve_lacam(g, inst, opt);
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
  EXPECT_GT(r.iterations, 0);
}

// One thread on a small instance: an unguided and a guided search take turns
// (counted iterations) until one has a plan. On the maze of seed 42 with 48
// agents the unguided search alone needs over 14,000 iterations, the race about
// 740 (the guided search wins); on the maze of seed 35 with 32 agents it is the
// other way round (unguided about 240, the race about twice that). The race
// must be close to the faster one on both. (Instances as POGEMA draws them.)
TEST(Lacam, SmallInstancesRaceTheUnguidedAndTheGuidedSearch) {
  struct Case {
    uint64_t seed;
    int agents;
    bool guided_wins;
  };
  for (const Case c : {Case{42, 48, true}, Case{35, 32, false}}) {
    const MapSpec map = generate_family("mazes", 1, c.seed).front();
    const Instance inst = make_instance(map, c.agents, c.seed);
    SolveOptions opt;
    opt.time_limit_ms = 60000;
    opt.anytime = false;
    opt.seed = c.seed;
    const SolveResult race = solve_lacam(map.grid, inst, opt);
    opt.guidance = false;  // no race: the unguided search alone
    const SolveResult unguided = solve_lacam(map.grid, inst, opt);
    ASSERT_TRUE(race.solved()) << c.seed;
    ASSERT_TRUE(unguided.solved()) << c.seed;
    expect_valid(map.grid, inst, race);
    if (c.guided_wins) {
      EXPECT_LT(4 * race.iterations, unguided.iterations) << "race " << race.iterations << ", unguided " << unguided.iterations;
    } else {
      EXPECT_GT(race.iterations, unguided.iterations) << "the unguided search should win here";
      // Both searches' turns double: the race costs at most about 4x the winner's own iterations.
      EXPECT_LE(race.iterations, 4 * unguided.iterations + 64) << "race " << race.iterations << ", unguided " << unguided.iterations;
    }
  }
}

TEST(Lacam, SolvesTrainingDistribution) {
  // The paper's expert data: random and maze maps 17-21 per side, 16-32 agents.
  for (uint64_t seed = 0; seed < 4; ++seed) {
    for (const char* family : {"random", "mazes"}) {
      const Grid g = generate_family(family, 1, seed).front().grid;
      const Instance inst = sample_instance(g, 32, seed);
      SolveOptions opt;
      opt.time_limit_ms = 2000;
      opt.anytime = false;
      const SolveResult r = solve_lacam(g, inst, opt);
      ASSERT_TRUE(r.solved()) << family << " seed " << seed;
      expect_valid(g, inst, r);
    }
  }
}

}  // namespace
}  // namespace mapfw::solvers
