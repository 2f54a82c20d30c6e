// Table-driven cases for POGEMA's `soft` collision rules (SPEC §3).
#include <gtest/gtest.h>

#include "mapfw/core/simulator.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

struct Case {
  const char* name;
  std::vector<std::string> map;
  std::vector<Cell> starts;
  std::vector<Action> actions;
  std::vector<Cell> expected;  // positions after one step
};

class SoftCollision : public ::testing::TestWithParam<Case> {};

TEST_P(SoftCollision, OneStep) {
  const Case& c = GetParam();
  const Grid g = test::grid_of(c.map);
  Instance inst;
  for (size_t i = 0; i < c.starts.size(); ++i) {
    inst.starts.push_back(g.id(c.starts[i]));
    inst.goals.push_back(g.id(c.starts[i]) == 0 ? 1 : 0);  // goals are irrelevant for one step
  }
  // goals must only differ from starts for the episode not to end at once
  Simulator sim(g, inst, {OnTarget::Nothing, 10});
  const auto executed = sim.step(c.actions);
  for (size_t i = 0; i < c.expected.size(); ++i) {
    EXPECT_EQ(g.cell(sim.positions()[i]), c.expected[i]) << c.name << ": agent " << i;
    const bool moved = !(c.expected[i] == c.starts[i]);
    EXPECT_EQ(executed[i] != kWait, moved) << c.name << ": executed action of agent " << i;
  }
}

// Coordinates are {row, col}; actions 0 wait, 1 up, 2 down, 3 left, 4 right.
INSTANTIATE_TEST_SUITE_P(
    Cases, SoftCollision,
    ::testing::Values(
        Case{"swap_both_stay", {"...."}, {{0, 1}, {0, 2}}, {kRight, kLeft}, {{0, 1}, {0, 2}}},
        Case{"follow_chain_moves", {"....."}, {{0, 0}, {0, 1}, {0, 2}}, {kRight, kRight, kRight}, {{0, 1}, {0, 2}, {0, 3}}},
        Case{"follow_chain_reverse_index", {"....."}, {{0, 2}, {0, 1}, {0, 0}}, {kRight, kRight, kRight}, {{0, 3}, {0, 2}, {0, 1}}},
        Case{"rotation_of_four", {"..", ".."}, {{0, 0}, {0, 1}, {1, 1}, {1, 0}}, {kRight, kDown, kLeft, kUp},
             {{0, 1}, {1, 1}, {1, 0}, {0, 0}}},
        Case{"lowest_index_wins", {"...", "..."}, {{0, 0}, {0, 2}}, {kRight, kLeft}, {{0, 1}, {0, 2}}},
        Case{"lowest_index_wins_reversed", {"...", "..."}, {{0, 2}, {0, 0}}, {kLeft, kRight}, {{0, 1}, {0, 0}}},
        Case{"into_waiting_agent", {"..."}, {{0, 0}, {0, 1}}, {kRight, kWait}, {{0, 0}, {0, 1}}},
        Case{"into_waiting_agent_lower_index_waits", {"..."}, {{0, 1}, {0, 0}}, {kWait, kRight}, {{0, 1}, {0, 0}}},
        Case{"cascade_of_three", {"....."}, {{0, 0}, {0, 1}, {0, 2}, {0, 3}}, {kRight, kRight, kRight, kWait},
             {{0, 0}, {0, 1}, {0, 2}, {0, 3}}},
        Case{"swap_blocks_follower", {"....", "#.##"}, {{0, 0}, {0, 1}, {1, 1}, {0, 2}}, {kRight, kRight, kWait, kLeft},
             // 1 and 3 swap, so both stay, and 0 cannot follow 1
             {{0, 0}, {0, 1}, {1, 1}, {0, 2}}},
        Case{"loser_blocks_chain", {"....", "...."}, {{0, 2}, {1, 1}, {0, 0}}, {kLeft, kUp, kRight},
             // agents 0 and 1 contest (0,1): 0 wins; agent 2 moves into (0,1) too and loses
             {{0, 1}, {1, 1}, {0, 0}}},
        Case{"winner_reverted_by_stayer", {"...", "..."}, {{0, 0}, {0, 1}, {1, 1}, {0, 2}}, {kDown, kDown, kWait, kLeft},
             // 1 moves into (1,1) where 2 waits: reverted; then 3's move into (0,1) is blocked by 1 staying
             {{1, 0}, {0, 1}, {1, 1}, {0, 2}}},
        Case{"into_obstacle", {".#."}, {{0, 0}}, {kRight}, {{0, 0}}},
        Case{"off_the_map", {"..", ".."}, {{0, 0}, {1, 1}}, {kUp, kRight}, {{0, 0}, {1, 1}}},
        Case{"follow_into_obstacle_blocked_leader", {"..#"}, {{0, 1}, {0, 0}}, {kRight, kRight}, {{0, 1}, {0, 0}}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Simulator, EpisodeEndsWhenAllOnGoalAtOnce) {
  const Grid g = test::grid_of({"...."});
  Instance inst{{g.id(0, 0), g.id(0, 3)}, {g.id(0, 1), g.id(0, 2)}};
  Simulator sim(g, inst, {OnTarget::Nothing, 50});
  sim.step({kRight, kWait});
  EXPECT_FALSE(sim.done());
  sim.step({kWait, kLeft});
  EXPECT_TRUE(sim.done());
  const auto m = sim.metrics();
  EXPECT_EQ(m.csr, 1.0);
  EXPECT_EQ(m.isr, 1.0);
  EXPECT_EQ(m.steps, 2);
  EXPECT_EQ(m.soc, 1 + 2);  // agent 0 arrived in step 1, agent 1 in step 2
  EXPECT_EQ(m.makespan, 2);
}

TEST(Simulator, LeavingTheGoalResetsSolveTimeAndFailedAgentsCostTheHorizon) {
  const Grid g = test::grid_of({"....."});
  Instance inst{{g.id(0, 0), g.id(0, 4)}, {g.id(0, 1), g.id(0, 2)}};
  Simulator sim(g, inst, {OnTarget::Nothing, 4});
  sim.step({kRight, kWait});  // agent 0 on goal after step 1
  sim.step({kRight, kWait});  // leaves it
  sim.step({kLeft, kWait});   // back after step 3
  sim.step({kWait, kWait});
  EXPECT_TRUE(sim.done());
  const auto m = sim.metrics();
  EXPECT_EQ(m.csr, 0.0);
  EXPECT_DOUBLE_EQ(m.isr, 0.5);
  EXPECT_EQ(m.soc, 3 + 4);
  EXPECT_EQ(m.makespan, 4);
}

TEST(Simulator, FinishModeAgentsLeaveAndStopBlocking) {
  const Grid g = test::grid_of({"...."});
  Instance inst{{g.id(0, 0), g.id(0, 2)}, {g.id(0, 1), g.id(0, 3)}};
  Simulator sim(g, inst, {OnTarget::Finish, 10});
  sim.step({kRight, kWait});  // agent 0 arrives and leaves the map
  EXPECT_FALSE(sim.active(0));
  EXPECT_FALSE(sim.done());
  sim.step({kWait, kRight});
  EXPECT_TRUE(sim.done());
  EXPECT_EQ(sim.metrics().csr, 1.0);
}

TEST(Simulator, FinishedAgentDoesNotBlock) {
  const Grid g = test::grid_of({"..."});
  // Agent 1 reaches (0,2) and leaves; agent 0 may then enter the cell agent 1 left behind.
  Instance inst{{g.id(0, 0), g.id(0, 1)}, {g.id(0, 1), g.id(0, 2)}};
  Simulator sim(g, inst, {OnTarget::Finish, 10});
  sim.step({kWait, kRight});
  EXPECT_FALSE(sim.active(1));
  sim.step({kRight, kWait});
  EXPECT_TRUE(sim.done());
}

TEST(Simulator, RejectsWrongActionCount) {
  const Grid g = test::grid_of({"..."});
  Simulator sim(g, Instance{{0}, {2}});
  EXPECT_THROW(sim.step({kWait, kWait}), std::invalid_argument);
}

}  // namespace
}  // namespace mapfw
