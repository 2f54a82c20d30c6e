// The step-wise policies in the core simulator.
#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/policy.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/solvers/pibt_policy.hpp"
#include "solver_test_util.hpp"

namespace mapfw::solvers {
namespace {

TEST(Policies, PibtPolicySolvesRandomMapsInSimulator) {
  int solved = 0;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    const Grid g = generate_random_map({}, seed).grid;
    Simulator sim(g, sample_instance(g, 16, seed), SimConfig{OnTarget::Nothing, 256});
    auto policy = make_pibt_policy();
    const EpisodeMetrics m = run_episode(sim, *policy, seed);
    solved += m.csr == 1.0;
  }
  EXPECT_GE(solved, 7);
}

TEST(Policies, PibtPolicyMatchesOneShotPibtMoves) {
  // The simulator executes PIBT's moves unchanged (no vertex or swap conflicts).
  const Grid g = generate_random_map({}, 1).grid;
  const Instance inst = sample_instance(g, 20, 1);
  Simulator sim(g, inst, SimConfig{OnTarget::Nothing, 64});
  auto policy = make_pibt_policy();
  policy->reset(sim, 0);
  std::vector<Action> actions;
  for (int t = 0; t < 20 && !sim.done(); ++t) {
    policy->act(sim, actions);
    const std::vector<Action> planned = actions;
    EXPECT_EQ(sim.step(actions), planned) << "t=" << t;
  }
}

TEST(Policies, LacamPolicyFollowsItsPlan) {
  const Grid g = generate_maze({}, 3).grid;
  const Instance inst = sample_instance(g, 16, 3);
  SolveOptions opt;
  opt.time_limit_ms = 200;
  SolveOptions check = opt;
  check.seed = 5;
  const SolveResult plan = solve_lacam(g, inst, check);
  ASSERT_TRUE(plan.solved());
  Simulator sim(g, inst, SimConfig{OnTarget::Nothing, 512});
  auto policy = make_lacam_policy(opt);
  const EpisodeMetrics m = run_episode(sim, *policy, 5);
  EXPECT_EQ(m.csr, 1.0);
  EXPECT_LE(m.soc, plan.cost.soc * 2);  // same solver, its own (anytime) plan
}

}  // namespace
}  // namespace mapfw::solvers
