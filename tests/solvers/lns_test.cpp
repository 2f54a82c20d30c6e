// The LNS refiner on its own and two refiners sharing one common plan through
// an Exchange (the multi-threaded anytime phase): the objective never rises,
// every plan stays valid, and after a final sync both copies are the same plan.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "lns_adaptive.hpp"

#include "lns_refiner.hpp"
#include "mapfw/core/generators.hpp"
#include "solver_test_util.hpp"

namespace mapfw::solvers::lns {
namespace {

RandomMapParams sides(int side) {
  RandomMapParams params;
  if (side > 0) params.min_side = params.max_side = side;
  return params;
}

struct Congested {
  Grid grid;
  Instance inst;
  Adjacency adj{grid};
  AgentDistances dist{grid, inst};
  Solution first;
  // side 0: a map of the training distribution (17-21 a side).
  explicit Congested(int side = 0, int agents = 60)
      : grid(generate_random_map(sides(side), 5).grid), inst(sample_instance(grid, agents, 5)) {
    SolveOptions opt;
    opt.anytime = false;  // the plain LaCAM plan: plenty left to refine
    opt.time_limit_ms = 5000;
    const SolveResult r = solve_lacam(grid, inst, opt);
    EXPECT_TRUE(r.solved());
    first = r.solution;
  }
  void expect_valid(const Solution& plan) const {
    const auto violations = validate_solution(grid, inst, plan);
    EXPECT_TRUE(violations.empty()) << (violations.empty() ? "" : violations.front().message);
  }
};

// On a long plateau every reward is 0; the weights must stay normal doubles (no
// subnormal decay) and an option that pays again must win the choice back.
TEST(AdaptiveChoice, ThousandsOfZeroRewardsLeaveNormalWeightsAndRecover) {
  AdaptiveChoice choice(3);
  Rng rng(1);
  for (int round = 0; round < 30000; ++round) choice.reward(choice.choose(rng), 0.0);
  for (double w : choice.weights()) {
    EXPECT_EQ(std::fpclassify(w), FP_NORMAL) << w;
    EXPECT_GT(w, 0.0);
  }
  for (int round = 0; round < 50; ++round) choice.reward(1, 5.0);
  int picked_one = 0;
  for (int draw = 0; draw < 1000; ++draw) picked_one += choice.choose(rng) == 1;
  EXPECT_GT(picked_one, 900);
}

// On small maps the refiner plans with the layered planner, on bigger ones
// with SIPP (Reservations::layered() tells which): both must keep this.
class LnsRefinerOnMaps : public testing::TestWithParam<int> {};

TEST_P(LnsRefinerOnMaps, NeverWorseAndValid) {
  const Congested c(GetParam(), GetParam() == 0 ? 60 : 150);
  EXPECT_EQ(Reservations(c.grid).layered(), c.grid.size() <= Reservations::kLayeredMaxCells);
  Refiner refiner(c.grid, c.inst, c.dist, c.adj, Objective::SumOfCosts, 3);
  refiner.load(c.first);
  const long start = refiner.cost();
  EXPECT_EQ(start, plan_cost(c.inst, c.first).soc);
  long previous = start;
  for (int round = 0; round < 300; ++round) {
    refiner.step();
    ASSERT_LE(refiner.cost(), previous);
    previous = refiner.cost();
  }
  const Solution plan = refiner.solution();
  c.expect_valid(plan);
  EXPECT_EQ(plan_cost(c.inst, plan).soc, refiner.cost());
  EXPECT_LT(refiner.cost(), start);  // many agents on a small map with the first LaCAM plan: LNS finds gains
}

// 0: 17-21 a side (layered planner); 36: 1296 cells (SIPP).
INSTANTIATE_TEST_SUITE_P(SmallAndBig, LnsRefinerOnMaps, testing::Values(0, 36));

// At the deadline a round gives up before it changes anything: same plan, same
// cost, still valid (the refiner may be asked for it right after).
TEST(LnsRefiner, RoundsAtAnExpiredDeadlineChangeNothing) {
  const Congested c;
  Refiner refiner(c.grid, c.inst, c.dist, c.adj, Objective::SumOfCosts, 3);
  refiner.load(c.first);
  const Deadline expired(0.0);
  refiner.set_deadline(&expired);
  const Solution before = refiner.solution();
  const long cost = refiner.cost();
  for (int round = 0; round < 20; ++round) EXPECT_FALSE(refiner.step());
  EXPECT_EQ(refiner.stats().timed_out, 20);
  EXPECT_EQ(refiner.stats().accepted, 0);
  EXPECT_EQ(refiner.cost(), cost);
  EXPECT_EQ(refiner.solution(), before);
  c.expect_valid(refiner.solution());
  // Without the deadline the same refiner improves the plan (its copy was left intact).
  refiner.set_deadline(nullptr);
  for (int round = 0; round < 300; ++round) refiner.step();
  EXPECT_LT(refiner.cost(), cost);
  c.expect_valid(refiner.solution());
  EXPECT_EQ(plan_cost(c.inst, refiner.solution()).soc, refiner.cost());
}

TEST(LnsRefiner, TwoRefinersShareOneCommonPlan) {
  const Congested c;
  Exchange exchange(2);
  Refiner a(c.grid, c.inst, c.dist, c.adj, Objective::SumOfCosts, 11);
  Refiner b(c.grid, c.inst, c.dist, c.adj, Objective::SumOfCosts, 12);
  a.attach(&exchange, 0);
  b.attach(&exchange, 1);
  const long start = plan_cost(c.inst, c.first).soc;
  {
    std::lock_guard lock(exchange.mutex());
    ASSERT_TRUE(exchange.rebase(c.first, start));
  }
  // Concurrent rounds: commits race, and each is re-checked against the other's.
  auto work = [](Refiner* r) {
    for (int round = 0; round < 100; ++round) r->step();
  };
  std::thread ta(work, &a), tb(work, &b);
  ta.join();
  tb.join();
  a.sync();
  b.sync();
  const Solution pa = a.solution(), pb = b.solution();
  c.expect_valid(pa);
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_EQ(plan_cost(c.inst, pa).soc, a.cost());
  EXPECT_LT(a.cost(), start);
  {
    std::lock_guard lock(exchange.mutex());
    EXPECT_EQ(exchange.cost(), a.cost());
  }
  EXPECT_GT(a.stats().adopted + b.stats().adopted, 0);  // each took the other's rounds

  // A plan from elsewhere (a search) starts a new epoch only if it is cheaper;
  // then both copies rejoin it.
  {
    std::lock_guard lock(exchange.mutex());
    EXPECT_FALSE(exchange.rebase(c.first, start));
  }
  Refiner other(c.grid, c.inst, c.dist, c.adj, Objective::SumOfCosts, 13);
  other.load(c.first);
  for (int round = 0; round < 3000 && other.cost() >= a.cost(); ++round) other.step();
  ASSERT_LT(other.cost(), a.cost()) << "a separate chain should overtake within 3000 rounds";
  {
    std::lock_guard lock(exchange.mutex());
    ASSERT_TRUE(exchange.rebase(other.solution(), other.cost()));
  }
  a.sync();
  b.sync();
  EXPECT_EQ(a.solution(), other.solution());
  EXPECT_EQ(b.cost(), other.cost());
  EXPECT_GE(a.stats().rejoins, 2);
}

}  // namespace
}  // namespace mapfw::solvers::lns
