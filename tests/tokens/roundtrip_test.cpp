// Encoder against decoder on real episodes (random and maze maps, random joint
// actions through the simulator), checked field by field against a plain
// full-BFS oracle written here, plus world targets for a known two-step case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <queue>
#include <vector>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/encoder.hpp"
#include "mapfw/tokens/world_targets.hpp"

using namespace mapfw;
using namespace mapfw::tokens;

namespace {

std::vector<int> bfs(const Grid& g, CellId from) {
  std::vector<int> d(g.size(), -1);
  std::queue<CellId> q;
  d[from] = 0;
  q.push(from);
  while (!q.empty()) {
    const CellId v = q.front();
    q.pop();
    for (Action a = kUp; a <= kRight; ++a) {
      const CellId u = g.move(v, a);
      if (u != kNoCell && d[u] < 0) d[u] = d[v] + 1, q.push(u);
    }
  }
  return d;
}

// Checks one decoded observation of agent i against the episode state.
void check_against_oracle(const Grid& g, const std::vector<CellId>& pos, const std::vector<CellId>& goals,
                          const std::vector<std::vector<int>>& history, int i, const DecodedObservation& d,
                          std::span<const int> slots) {
  const Cell c0 = g.cell(pos[i]);
  const auto to_goal = bfs(g, goals[i]);
  for (int dr = -5; dr <= 5; ++dr)
    for (int dc = -5; dc <= 5; ++dc) {
      const int r = c0.row + dr, c = c0.col + dc;
      const CostCell& cell = d.at(dr, dc);
      if (!g.is_free(r, c) || to_goal[g.id(r, c)] < 0) {
        ASSERT_EQ(cell.kind, CostCell::Kind::Blocked);
        continue;
      }
      const int v = to_goal[g.id(r, c)] - to_goal[pos[i]];
      if (v > 20) ASSERT_EQ(cell.kind, CostCell::Kind::Above);
      else if (v < -20) ASSERT_EQ(cell.kind, CostCell::Kind::Below);
      else ASSERT_EQ(cell, (CostCell{CostCell::Kind::Value, v}));
    }
  // Neighbour set and order from a full BFS from the observer.
  const auto from_self = bfs(g, pos[i]);
  std::vector<std::pair<int, int>> cand;
  for (int j = 0; j < static_cast<int>(pos.size()); ++j) {
    const Cell cj = g.cell(pos[j]);
    if (std::abs(cj.row - c0.row) <= 5 && std::abs(cj.col - c0.col) <= 5 && from_self[pos[j]] >= 0)
      cand.emplace_back(from_self[pos[j]], j);
  }
  std::sort(cand.begin(), cand.end());
  if (cand.size() > 13) cand.resize(13);
  ASSERT_EQ(d.agents.size(), cand.size());
  for (size_t k = 0; k < cand.size(); ++k) {
    const int j = cand[k].second;
    ASSERT_EQ(slots[k], j);
    const DecodedAgent& a = d.agents[k];
    const Cell cj = g.cell(pos[j]), gj = g.cell(goals[j]);
    EXPECT_EQ(a.rel_row, cj.row - c0.row);
    EXPECT_EQ(a.rel_col, cj.col - c0.col);
    EXPECT_EQ(a.goal_row, std::clamp(gj.row - c0.row, -20, 20));
    EXPECT_EQ(a.goal_col, std::clamp(gj.col - c0.col, -20, 20));
    for (int h = 0; h < 5; ++h) EXPECT_EQ(a.history[h], history[j][h]);
    const auto dj = bfs(g, goals[j]);
    for (Action m = kUp; m <= kRight; ++m) {
      const CellId u = g.move(pos[j], m);
      EXPECT_EQ(a.greedy[m - 1], u != kNoCell && dj[u] < dj[pos[j]]);
    }
  }
}

void run_episode_checks(const MapSpec& map, int agents, uint64_t seed, int steps) {
  const Grid& g = map.grid;
  Simulator sim(g, sample_instance(g, agents, seed), SimConfig{OnTarget::Nothing, steps});
  ObservationEncoder enc(g);
  enc.reset(sim);
  std::vector<std::vector<int>> history(agents, std::vector<int>(5, -1));
  Rng rng(seed);
  std::vector<uint8_t> tokens(agents * kSeqLen);
  std::vector<int> slots(agents * kMaxAgents);
  std::vector<Action> actions(agents);
  for (int t = 0; t <= steps; ++t) {
    enc.encode_all(tokens, slots);
    for (int i = 0; i < agents; ++i) {
      const std::span<const uint8_t> obs(tokens.data() + i * kSeqLen, kSeqLen);
      const DecodedObservation d = decode(obs);
      const Observation back = encode_tokens(d);
      ASSERT_TRUE(std::equal(back.begin(), back.end(), obs.begin())) << "agent " << i << " step " << t;
      check_against_oracle(g, sim.positions(), sim.goals(), history, i, d,
                           std::span<const int>(slots.data() + i * kMaxAgents, kMaxAgents));
      if (::testing::Test::HasFatalFailure()) return;
    }
    if (t == steps || sim.done()) break;
    for (auto& a : actions) a = static_cast<Action>(rng.below(5));
    const auto& executed = sim.step(actions);
    for (int i = 0; i < agents; ++i) {
      history[i].erase(history[i].begin());
      history[i].push_back(executed[i]);
    }
    enc.step(sim);
  }
}

}  // namespace

TEST(RoundTrip, RandomMapEpisode) {
  run_episode_checks(generate_random_map({}, 3), 24, 11, 30);
}

TEST(RoundTrip, MazeEpisode) {
  run_episode_checks(generate_maze({}, 5), 32, 7, 30);
}

TEST(WorldTargets, KnownTwoStepCase) {
  // A 1x6 corridor: agent 0 moves right from col 1 towards its goal at col 4
  // while agent 1 waits on its goal at col 5.
  const Grid g = Grid::empty(1, 6);
  ObservationEncoder enc(g);
  std::vector<CellId> pos = {1, 5};
  const std::vector<CellId> goals = {4, 5};
  enc.reset(pos, goals);
  Observation o0, o1;
  enc.encode(0, o0);
  pos = {2, 5};
  enc.step(pos, std::vector<Action>{kRight, kWait});
  enc.encode(0, o1);
  const WorldTargets t = world_targets(o0, o1);
  // Cost-to-go of o_{t+1}, seen from col 2: the goal (col 4) is at dc = +2.
  EXPECT_EQ(t.target_logit[window_pos(0, 2)], value_token(-2));
  EXPECT_EQ(t.target_logit[window_pos(0, 3)], value_token(-1));  // col 5 is one past the goal
  EXPECT_EQ(t.target_logit[window_pos(0, -3)], kTokBlocked);     // off the map now
  EXPECT_EQ(t.region[window_pos(0, -3)], Region::CostToGo);
  // Slot 0 stays at (0,0): Δ = 0; its goal offset shrinks from 3 to 2.
  EXPECT_EQ(t.target_logit[block_pos(0, kOffRelCol)], 2);
  EXPECT_EQ(t.target_logit[block_pos(0, kOffGoalCol)], value_token(2));
  // The newest history token of slot 0 is the observer's own action a_t.
  EXPECT_EQ(t.target_logit[kOwnLastActionPos], action_token(kRight));
  EXPECT_EQ(t.target_logit[block_pos(0, kOffHistory)], kTokNoAction);
  EXPECT_EQ(t.target_logit[block_pos(0, kOffGreedy)], greedy_token(false, false, false, true));
  // Slot 1 (agent 1) is seen 3 cells right, then 4 -> 3: Δ = -1 -> class 1.
  EXPECT_EQ(t.target_logit[block_pos(1, kOffRelCol)], 1);
  EXPECT_EQ(t.target_logit[block_pos(1, kOffGoalCol)], value_token(3));
  EXPECT_EQ(t.target_logit[block_pos(1, kOffHistory + 4)], action_token(kWait));
  EXPECT_EQ(t.target_logit[block_pos(1, kOffGreedy)], kTokGreedyBase);  // at its goal: 0000
  // Empty slots and the pads are not supervised.
  EXPECT_EQ(t.region[block_pos(2, 0)], Region::Ignored);
  EXPECT_EQ(t.region[kReadoutPos], Region::Ignored);
}
