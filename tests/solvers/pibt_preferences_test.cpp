// PIBT driven by per-agent action preferences (PibtStepper with action scores):
// the collision shield of the learned policies. Whatever the preferences, the
// joint move is conflict-free; when the preferred moves do not conflict, they
// are taken unchanged; under a conflict the loser takes its next preference.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/solvers/pibt_stepper.hpp"
#include "solver_test_util.hpp"

namespace mapfw::solvers {
namespace {

// Cells after `actions`, or a failure message for a move into a wall, a vertex
// conflict or a swap conflict (checked here directly, not by the simulator).
std::string joint_move_error(const Simulator& sim, const std::vector<Action>& actions, Config& next) {
  const Grid& g = sim.grid();
  const Config& now = sim.positions();
  const int n = sim.num_agents();
  next.assign(n, kNoCell);
  for (int i = 0; i < n; ++i) {
    if (!sim.active(i)) continue;
    next[i] = g.move(now[i], actions[i]);
    if (next[i] == kNoCell) return "agent " + std::to_string(i) + " moves into a wall";
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (next[i] == kNoCell || next[j] == kNoCell) continue;
      if (next[i] == next[j]) return "vertex conflict of agents " + std::to_string(i) + ", " + std::to_string(j);
      if (next[i] == now[j] && next[j] == now[i] && now[i] != now[j])
        return "swap conflict of agents " + std::to_string(i) + ", " + std::to_string(j);
    }
  return "";
}

std::vector<float> random_scores(Rng& rng, int agents) {
  std::vector<float> s(static_cast<size_t>(agents) * 5);
  for (float& x : s) x = static_cast<float>(rng.uniform() * 4.0 - 2.0);
  return s;
}

TEST(PibtPreferences, RandomPreferencesNeverCollide) {
  // Dense random maps, preferences redrawn at every step: thousands of joint moves.
  int steps = 0, moved = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const Grid g = generate_random_map({}, seed).grid;
    Simulator sim(g, sample_instance(g, 32 + static_cast<int>(seed) * 4, seed), SimConfig{OnTarget::Nothing, 128});
    PibtStepper stepper(sim, seed, /*swap=*/false);
    Rng rng(100 + seed);
    std::vector<Action> actions;
    Config next;
    for (int t = 0; t < 100; ++t) {
      const std::vector<float> scores = random_scores(rng, sim.num_agents());
      stepper.act(sim, actions, scores);
      ASSERT_EQ(joint_move_error(sim, actions, next), "") << "seed " << seed << " t " << t;
      const std::vector<Action> planned = actions;
      ASSERT_EQ(sim.step(actions), planned) << "the simulator reverted a move, seed " << seed << " t " << t;
      moved += static_cast<int>(std::count_if(planned.begin(), planned.end(), [](Action a) { return a != kWait; }));
      ++steps;
    }
  }
  EXPECT_EQ(steps, 1200);
  EXPECT_GT(moved, steps * 10);  // the agents really move, they do not just wait
}

// Scores of a goal-seeking policy: minus the distance to the goal after the move.
std::vector<float> goal_scores(const Simulator& sim, const AgentDistances& dist) {
  std::vector<float> s(static_cast<size_t>(sim.num_agents()) * 5, -std::numeric_limits<float>::infinity());
  for (int i = 0; i < sim.num_agents(); ++i) {
    if (!sim.active(i)) continue;
    for (int a = 0; a < kNumActions; ++a) {
      const CellId u = sim.grid().move(sim.positions()[i], static_cast<Action>(a));
      if (u != kNoCell) s[static_cast<size_t>(i) * 5 + a] = -static_cast<float>(dist.get(i, u));
    }
  }
  return s;
}

TEST(PibtPreferences, AbsentAgentsInFinishModeAreSkipped) {
  const Grid g = generate_random_map({}, 3).grid;
  Simulator sim(g, sample_instance(g, 40, 3), SimConfig{OnTarget::Finish, 200});
  const AgentDistances dist(g, sim.instance());
  PibtStepper stepper(sim, 3, false);
  std::vector<Action> actions;
  Config next;
  int absent_steps = 0;
  while (!sim.done()) {
    stepper.act(sim, actions, goal_scores(sim, dist));
    for (int i = 0; i < sim.num_agents(); ++i)
      if (!sim.active(i)) {
        EXPECT_EQ(actions[i], kWait);
        ++absent_steps;
      }
    ASSERT_EQ(joint_move_error(sim, actions, next), "") << "t " << sim.t();
    sim.step(actions);
  }
  EXPECT_GT(absent_steps, 0);  // some agents arrived and left while others still moved
}

// Scores whose argmax is `wanted` for every agent, the other four random below it.
std::vector<float> scores_preferring(Rng& rng, const std::vector<Action>& wanted) {
  std::vector<float> s = random_scores(rng, static_cast<int>(wanted.size()));
  for (size_t i = 0; i < wanted.size(); ++i) s[i * 5 + wanted[i]] = 3.0f;
  return s;
}

TEST(PibtPreferences, ConflictFreePreferencesAreTakenUnchanged) {
  int checked = 0, moving = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const Grid g = generate_random_map({}, seed).grid;
    Simulator sim(g, sample_instance(g, 40, seed), SimConfig{OnTarget::Nothing, 64});
    PibtStepper stepper(sim, seed, false);
    Rng rng(7 + seed);
    std::vector<Action> wanted(sim.num_agents()), actions;
    Config next;
    for (int t = 0; t < 40; ++t) {
      // A joint move without conflicts: random valid moves, each agent keeping
      // its move only when it clashes with none chosen before (else it waits,
      // which is always safe once its own cell is not taken).
      for (int i = 0; i < sim.num_agents(); ++i) {
        wanted[i] = kWait;
        const Action a = static_cast<Action>(rng.below(kNumActions));
        if (g.move(sim.positions()[i], a) == kNoCell) continue;
        wanted[i] = a;
        std::vector<Action> trial(wanted.begin(), wanted.begin() + i + 1);
        trial.resize(sim.num_agents(), kWait);
        if (joint_move_error(sim, trial, next) != "") wanted[i] = kWait;
      }
      if (joint_move_error(sim, wanted, next) != "") continue;  // a later wait was blocked: skip this draw
      stepper.act(sim, actions, scores_preferring(rng, wanted));
      ASSERT_EQ(actions, wanted) << "seed " << seed << " t " << t;
      moving += static_cast<int>(std::count_if(wanted.begin(), wanted.end(), [](Action a) { return a != kWait; }));
      ++checked;
      sim.step(actions);
    }
  }
  EXPECT_GT(checked, 300);
  EXPECT_GT(moving, checked * 10);
}

TEST(PibtPreferences, TheLoserOfAConflictTakesItsNextPreference) {
  // Two agents on an open row both want the middle cell; the one PIBT ranks
  // first gets it, the other one's second choice is to move away.
  const Grid g = test::ascii_grid("....\n....\n");
  const Instance inst = test::make_inst(g, {{{0, 0}, {0, 3}}, {{0, 2}, {0, 0}}});
  Simulator sim(g, inst);
  PibtStepper stepper(sim, 0, false);
  // agent 0: right, then down; agent 1: left, then down.
  std::vector<float> s(10, -1.0f);
  s[0 * 5 + kRight] = 2.0f;
  s[0 * 5 + kDown] = 1.0f;
  s[1 * 5 + kLeft] = 2.0f;
  s[1 * 5 + kDown] = 1.0f;
  std::vector<Action> actions;
  stepper.act(sim, actions, s);
  const bool first_wins = actions[0] == kRight;
  EXPECT_EQ(actions[first_wins ? 0 : 1], first_wins ? kRight : kLeft);
  EXPECT_EQ(actions[first_wins ? 1 : 0], kDown);
}

TEST(PibtPreferences, WrongNumberOfScoresIsRejected) {
  const Grid g = generate_empty(4, 4).grid;
  Simulator sim(g, sample_instance(g, 3, 0));
  PibtStepper stepper(sim, 0, false);
  std::vector<Action> actions;
  const std::vector<float> scores(14, 0.0f);
  EXPECT_THROW(stepper.act(sim, actions, scores), std::invalid_argument);
}

}  // namespace
}  // namespace mapfw::solvers
