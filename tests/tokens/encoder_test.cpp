// Hand-worked observation cases: a corner agent, unreachable and
// out-of-window neighbours, clipped goal offsets and cost-to-go, history before
// t = 0 and executed (reverted) moves, greedy bits at the goal, BFS ordering.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "grid_fixtures.hpp"
#include "mapfw/core/distance.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/encoder.hpp"

using namespace mapfw;
using namespace mapfw::tokens;
using mapfw::tokens::testing::grid_from_rows;

namespace {
struct Encoded {
  Observation tokens;
  std::array<int, kMaxAgents> slots;
};
Encoded encode_one(const ObservationEncoder& enc, int agent) {
  Encoded e;
  enc.encode(agent, e.tokens, e.slots);
  return e;
}
std::vector<int> shown(const Encoded& e) {
  std::vector<int> v;
  for (int s : e.slots)
    if (s >= 0) v.push_back(s);
  return v;
}
}  // namespace

TEST(Encoder, AgentInTheMapCorner) {
  const Grid grid = Grid::empty(4, 4);
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  const std::vector<CellId> pos = {grid.id(0, 0)}, goal = {grid.id(2, 3)};
  enc.reset(pos, goal);
  const Encoded e = encode_one(enc, 0);
  // Above and left of the corner, and beyond row/col 3, is the padding: blocked.
  for (int d = -5; d <= 5; ++d) {
    EXPECT_EQ(e.tokens[window_pos(-1, d)], kTokBlocked);
    EXPECT_EQ(e.tokens[window_pos(d, -1)], kTokBlocked);
    EXPECT_EQ(e.tokens[window_pos(4, d)], kTokBlocked);
    EXPECT_EQ(e.tokens[window_pos(d, 4)], kTokBlocked);
  }
  // Distance to (2,3) minus the centre's 5.
  EXPECT_EQ(e.tokens[window_pos(0, 0)], value_token(0));
  EXPECT_EQ(e.tokens[window_pos(0, 1)], value_token(-1));
  EXPECT_EQ(e.tokens[window_pos(2, 3)], value_token(-5));
  EXPECT_EQ(e.tokens[window_pos(3, 0)], value_token(-1));  // (3,0): 1 + 3 = 4
  EXPECT_EQ(e.tokens[window_pos(0, 3)], value_token(-3));  // (0,3): 2 + 0 = 2
  // Own block: at (0,0), goal (2,3), no history, greedy down and right.
  const int b = block_pos(0, 0);
  EXPECT_EQ(e.tokens[b + kOffRelRow], value_token(0));
  EXPECT_EQ(e.tokens[b + kOffRelCol], value_token(0));
  EXPECT_EQ(e.tokens[b + kOffGoalRow], value_token(2));
  EXPECT_EQ(e.tokens[b + kOffGoalCol], value_token(3));
  for (int i = 0; i < kHistoryLen; ++i) EXPECT_EQ(e.tokens[b + kOffHistory + i], kTokNoAction);
  EXPECT_EQ(e.tokens[b + kOffGreedy], greedy_token(false, true, false, true));
  EXPECT_EQ(shown(e), std::vector<int>{0});
  for (int p = block_pos(1, 0); p < kSeqLen; ++p) EXPECT_EQ(e.tokens[p], kTokPad) << p;
}

TEST(Encoder, UnreachableAndOutOfWindowNeighbours) {
  // A full wall at column 3 splits the map; agent 1 is behind it (unreachable),
  // agent 2 is at Chebyshev 6 (outside the window), agent 3 at exactly 5.
  const Grid grid = grid_from_rows({
      "...#....",
      "...#....",
      "...#....",
      "...#....",
      "...#....",
      "...#....",
      "...#....",
  });
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  const std::vector<CellId> pos = {grid.id(0, 0), grid.id(0, 4), grid.id(6, 0), grid.id(5, 2)};
  const std::vector<CellId> goal = {grid.id(1, 0), grid.id(1, 4), grid.id(6, 1), grid.id(5, 1)};
  enc.reset(pos, goal);
  const Encoded e = encode_one(enc, 0);
  EXPECT_EQ(shown(e), (std::vector<int>{0, 3}));
  // The cells behind the wall are in another component: blocked, not far away.
  EXPECT_EQ(e.tokens[window_pos(0, 4)], kTokBlocked);
  EXPECT_EQ(e.tokens[window_pos(0, 3)], kTokBlocked);
  // Agent 3 in slot 1: relative (5, 2), goal (5, 1) relative to the observer.
  const int b = block_pos(1, 0);
  EXPECT_EQ(e.tokens[b + kOffRelRow], value_token(5));
  EXPECT_EQ(e.tokens[b + kOffRelCol], value_token(2));
  EXPECT_EQ(e.tokens[b + kOffGoalRow], value_token(5));
  EXPECT_EQ(e.tokens[b + kOffGoalCol], value_token(1));
  EXPECT_EQ(e.tokens[b + kOffGreedy], greedy_token(false, false, true, false));
}

TEST(Encoder, ClippedGoalOffsetsAndCostToGo) {
  // Row 1 is a wall except at the far right: the cell just across the wall is
  // 58 steps further from the goal than the observer (clipped to +40), and
  // from the other side the observer's side is 58 closer (clipped to -40).
  const Grid grid = grid_from_rows({
      "..............................",
      "#############################.",
      "..............................",
  });
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  const std::vector<CellId> pos = {grid.id(0, 0), grid.id(2, 0)};
  const std::vector<CellId> goal = {grid.id(0, 1), grid.id(0, 29)};
  enc.reset(pos, goal);
  const Encoded a = encode_one(enc, 0);
  EXPECT_EQ(a.tokens[window_pos(2, 0)], kTokAbove);     // 59 - 1 = 58 > 20
  EXPECT_EQ(a.tokens[window_pos(0, 1)], value_token(-1));
  EXPECT_EQ(a.tokens[window_pos(0, 5)], value_token(3));
  EXPECT_EQ(a.tokens[window_pos(1, 0)], kTokBlocked);
  // Agent 1 is reachable only around the wall (BFS distance 60) but within
  // Chebyshev 5: it is a neighbour; its goal (0,29) is 29 columns away: clamped to 20.
  EXPECT_EQ(shown(a), (std::vector<int>{0, 1}));
  const int b = block_pos(1, 0);
  EXPECT_EQ(a.tokens[b + kOffGoalRow], value_token(0));
  EXPECT_EQ(a.tokens[b + kOffGoalCol], value_token(20));
  // Seen from agent 1 (distance 31 to its goal at (0,29)): the cell (0,0) is 29 away, -2 relative.
  const Encoded c = encode_one(enc, 1);
  EXPECT_EQ(c.tokens[window_pos(-2, 0)], value_token(-2));
  EXPECT_EQ(c.tokens[block_pos(0, kOffGoalCol)], value_token(20));

  // Now with the goal across the wall from agent 0: the observer side is far below.
  const std::vector<CellId> goal2 = {grid.id(2, 1), grid.id(0, 29)};
  enc.reset(pos, goal2);
  const Encoded d = encode_one(enc, 0);
  EXPECT_EQ(d.tokens[window_pos(2, 1)], kTokBelow);  // 0 - 58
  EXPECT_EQ(d.tokens[window_pos(0, 0)], value_token(0));
}

TEST(Encoder, HistoryBeforeStartAndExecutedMoves) {
  const Grid grid = Grid::empty(5, 5);
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  std::vector<CellId> pos = {grid.id(2, 2), grid.id(2, 3)};
  const std::vector<CellId> goal = {grid.id(0, 0), grid.id(4, 4)};
  enc.reset(pos, goal);
  // Step 1: agent 0 moves up, agent 1 waits.
  pos = {grid.id(1, 2), grid.id(2, 3)};
  enc.step(pos, std::vector<Action>{kUp, kWait});
  // Step 2: agent 0 left; agent 1's move was reverted, so it executed wait.
  pos = {grid.id(1, 1), grid.id(2, 3)};
  enc.step(pos, std::vector<Action>{kLeft, kWait});
  EXPECT_EQ(enc.t(), 2);
  const Encoded e = encode_one(enc, 0);
  const Token expect0[kHistoryLen] = {kTokNoAction, kTokNoAction, kTokNoAction, action_token(kUp),
                                      action_token(kLeft)};
  for (int i = 0; i < kHistoryLen; ++i) EXPECT_EQ(e.tokens[block_pos(0, kOffHistory + i)], expect0[i]) << i;
  EXPECT_EQ(shown(e), (std::vector<int>{0, 1}));
  EXPECT_EQ(e.tokens[block_pos(1, kOffHistory + 3)], action_token(kWait));
  EXPECT_EQ(e.tokens[block_pos(1, kOffHistory + 4)], action_token(kWait));
  EXPECT_EQ(e.tokens[block_pos(1, kOffHistory + 2)], kTokNoAction);
  // Five more steps push the `n`s out.
  for (int s = 0; s < 5; ++s) enc.step(pos, std::vector<Action>{kWait, kWait});
  const Encoded f = encode_one(enc, 0);
  for (int i = 0; i < kHistoryLen; ++i) EXPECT_EQ(f.tokens[block_pos(0, kOffHistory + i)], action_token(kWait));
}

TEST(Encoder, GreedyBits) {
  const Grid grid = Grid::empty(5, 5);
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  const std::vector<CellId> pos = {grid.id(2, 2), grid.id(4, 4), grid.id(0, 4)};
  const std::vector<CellId> goal = {grid.id(0, 0), grid.id(4, 4), grid.id(0, 2)};
  enc.reset(pos, goal);
  EXPECT_EQ(encode_one(enc, 0).tokens[block_pos(0, kOffGreedy)], greedy_token(true, false, true, false));  // 1010
  EXPECT_EQ(encode_one(enc, 1).tokens[block_pos(0, kOffGreedy)], greedy_token(false, false, false, false));  // at goal
  EXPECT_EQ(encode_one(enc, 2).tokens[block_pos(0, kOffGreedy)], greedy_token(false, false, true, false));
}

TEST(Encoder, NeighboursOrderedByBfsDistanceThenIndex) {
  // The observer at (2,0). Agent 1 at (0,0) is 2 cells away in a straight line
  // but the wall makes its BFS distance 6; agent 2 at (2,3) is 3 away;
  // agents 3 and 4 are both at BFS distance 1: index order.
  const Grid grid = grid_from_rows({
      "....",
      "##.#",
      "....",
      "....",
  });
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  const std::vector<CellId> pos = {grid.id(2, 0), grid.id(0, 0), grid.id(2, 3), grid.id(3, 0), grid.id(2, 1)};
  const std::vector<CellId> goal = {grid.id(3, 3), grid.id(0, 1), grid.id(3, 2), grid.id(3, 1), grid.id(2, 2)};
  enc.reset(pos, goal);
  EXPECT_EQ(shown(encode_one(enc, 0)), (std::vector<int>{0, 3, 4, 2, 1}));
}

TEST(Encoder, AtMostThirteenAgents) {
  const Grid grid = Grid::empty(11, 11);
  std::vector<CellId> pos, goal;
  for (int i = 0; i < 30; ++i) {
    pos.push_back(grid.id(i / 11, i % 11));
    goal.push_back(grid.id(10 - i / 11, 10 - i % 11));
  }
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  enc.reset(pos, goal);
  const Encoded e = encode_one(enc, 0);
  const auto s = shown(e);
  ASSERT_EQ(s.size(), 13u);
  // BFS distance on an empty grid is Manhattan: 0; 1 (1, 11); 2 (2, 12, 22); 3 (3, 13, 23); 4 (4, 14, 24, ...)
  EXPECT_EQ(s, (std::vector<int>{0, 1, 11, 2, 12, 22, 3, 13, 23, 4, 14, 24, 5}));
  for (int p = kPadsBegin; p < kSeqLen; ++p) EXPECT_EQ(e.tokens[p], kTokPad);
}

TEST(Encoder, EncodeAllMatchesSingleAgentCallsAndThreads) {
  const Grid grid = Grid::empty(9, 9);
  std::vector<CellId> pos, goal;
  for (int i = 0; i < 20; ++i) {
    pos.push_back(grid.id((i * 7) % 9, (i * 4) % 9 + 0));
    goal.push_back(grid.id((i * 5 + 3) % 9, (i * 2 + 1) % 9));
  }
  // Distinct positions are required.
  std::sort(pos.begin(), pos.end());
  pos.erase(std::unique(pos.begin(), pos.end()), pos.end());
  goal.resize(pos.size());
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  enc.reset(pos, goal);
  const size_t n = pos.size();
  std::vector<uint8_t> all(n * kSeqLen), threaded(n * kSeqLen);
  std::vector<int> slots(n * kMaxAgents);
  enc.encode_all(all, slots);
  enc.encode_all(threaded, {}, 3);
  EXPECT_EQ(all, threaded);
  for (size_t i = 0; i < n; ++i) {
    const Encoded e = encode_one(enc, static_cast<int>(i));
    EXPECT_TRUE(std::equal(e.tokens.begin(), e.tokens.end(), all.begin() + i * kSeqLen));
    EXPECT_TRUE(std::equal(e.slots.begin(), e.slots.end(), slots.begin() + i * kMaxAgents));
  }
}

TEST(Encoder, RejectsBadEpisodes) {
  const Grid grid = grid_from_rows({"..#", "..."});
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  EXPECT_THROW(enc.reset(std::vector<CellId>{0, 1}, std::vector<CellId>{3}), std::invalid_argument);
  EXPECT_THROW(enc.reset(std::vector<CellId>{2}, std::vector<CellId>{3}), std::invalid_argument);  // obstacle
  EXPECT_THROW(enc.reset(std::vector<CellId>{0, 0}, std::vector<CellId>{3, 4}), std::invalid_argument);
  enc.reset(std::vector<CellId>{0}, std::vector<CellId>{3});
  EXPECT_THROW(enc.step(std::vector<CellId>{1}, std::vector<Action>{7}), std::invalid_argument);
}

TEST(Encoder, AgentsThatLeftTheMapAreHidden) {
  // "finish" mode: agent 1 reached its goal and left; agent 2 now stands on that cell.
  const Grid grid = Grid::empty(3, 3);
  ObservationEncoder enc(std::make_shared<DistanceCache>(std::make_shared<Grid>(grid)));
  enc.reset(std::vector<CellId>{0, 1, 5}, std::vector<CellId>{8, 2, 6});
  enc.step(std::vector<CellId>{0, 2, 2}, std::vector<Action>{kWait, kRight, kUp}, std::vector<uint8_t>{1, 0, 1});
  Observation o;
  std::array<int, kMaxAgents> slots;
  enc.encode(0, o, slots);
  EXPECT_EQ(slots[0], 0);
  EXPECT_EQ(slots[1], 2);
  EXPECT_EQ(slots[2], -1);
}
