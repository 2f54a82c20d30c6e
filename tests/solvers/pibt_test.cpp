// PIBT: the one-step generator's guarantees and the one-shot solver.
#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "mapfw/solvers/priorities.hpp"
#include "solver_test_util.hpp"

namespace mapfw::solvers {
namespace {

using test::ascii_grid;
using test::expect_valid;
using test::make_inst;

TEST(PibtStep, SuccessorIsConflictFreeAndRespectsConstraints) {
  const Grid g = generate_random_map({}, 3).grid;
  const Instance inst = sample_instance(g, 40, 11);
  const AgentDistances dist(g, inst);
  const Adjacency adj(g);
  PibtStep step(g, adj, inst.goals, dist, 5, true);
  Priorities pr(g, inst, dist);
  std::vector<int> order;
  pr.sorted_order(order);
  Config from = inst.starts;
  for (int t = 0; t < 30; ++t) {
    Config to(inst.size(), kNoCell);
    // Constrain the top agent to stay: the others must plan around it.
    to[order[0]] = from[order[0]];
    if (!step.generate(from, to, order)) continue;
    EXPECT_EQ(to[order[0]], from[order[0]]);
    const Solution two{from, to};
    Instance step_inst{from, to};
    EXPECT_TRUE(validate_solution(g, step_inst, two).empty()) << "t=" << t;
    from = to;
  }
}

TEST(PibtStep, ClashingConstraintsFail) {
  const Grid g = ascii_grid("...");
  const Instance inst = make_inst(g, {{{0, 0}, {0, 2}}, {{0, 2}, {0, 0}}});
  const AgentDistances dist(g, inst);
  const Adjacency adj(g);
  PibtStep step(g, adj, inst.goals, dist, 1, true);
  Config to = {g.id(0, 1), g.id(0, 1)};  // both into the middle
  EXPECT_FALSE(step.generate(inst.starts, to, {0, 1}));
  Config swap = {g.id(0, 1), kNoCell};
  Instance adjacent = make_inst(g, {{{0, 0}, {0, 1}}, {{0, 1}, {0, 0}}});
  Config swap_both = {g.id(0, 1), g.id(0, 0)};  // a swap across an edge
  EXPECT_FALSE(step.generate(adjacent.starts, swap_both, {0, 1}));
}

TEST(PibtSolver, SingleAgentFollowsShortestPath) {
  const Grid g = ascii_grid(".....");
  const Instance inst = make_inst(g, {{{0, 0}, {0, 4}}});
  const SolveResult r = solve_pibt(g, inst, {});
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
  EXPECT_EQ(r.cost.soc, 4);
  EXPECT_EQ(r.cost.makespan, 4);
}

TEST(PibtSolver, SwapPassesInTJunction) {
  // Two agents exchange ends of a corridor with one side pocket: the swap
  // extension lets them pass (plain PIBT would deadlock here).
  const Grid g = ascii_grid("#.#\n...");
  const Instance inst = make_inst(g, {{{1, 0}, {1, 2}}, {{1, 2}, {1, 0}}});
  const SolveResult r = solve_pibt(g, inst, {});
  ASSERT_TRUE(r.solved());
  expect_valid(g, inst, r);
}

TEST(PibtSolver, SolvesRandomMapsAndIsDeterministic) {
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const Grid g = generate_random_map({}, seed).grid;
    const Instance inst = sample_instance(g, 24, seed);
    SolveOptions opt;
    opt.seed = seed;
    const SolveResult a = solve_pibt(g, inst, opt);
    const SolveResult b = solve_pibt(g, inst, opt);
    expect_valid(g, inst, a);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.solution, b.solution);
  }
}

TEST(PibtSolver, UnsolvableEndsWithNoSolution) {
  const Grid g = ascii_grid("..");
  const Instance inst = make_inst(g, {{{0, 0}, {0, 1}}, {{0, 1}, {0, 0}}});
  const SolveResult r = solve_pibt(g, inst, {});
  EXPECT_EQ(r.status, "no solution");
  expect_valid(g, inst, r);
}

}  // namespace
}  // namespace mapfw::solvers
