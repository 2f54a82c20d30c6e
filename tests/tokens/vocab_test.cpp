// Vocabulary ids and layout offsets against the MAPF-GPT tables (reference/mapf-gpt.md §1.3-1.4).
#include <gtest/gtest.h>

#include "mapfw/tokens/vocab.hpp"

using namespace mapfw::tokens;

TEST(Vocab, IdsMatchTheMapfGptTable) {
  EXPECT_EQ(value_token(-20), 0);
  EXPECT_EQ(value_token(0), 20);
  EXPECT_EQ(value_token(20), 40);
  EXPECT_EQ(token_value(0), -20);
  EXPECT_EQ(token_value(40), 20);
  EXPECT_EQ(token_value(kTokBlocked), -80);
  EXPECT_EQ(token_value(kTokBelow), -40);
  EXPECT_EQ(token_value(kTokAbove), 40);
  EXPECT_EQ(kTokNoAction, 44);
  EXPECT_EQ(action_token(0), 45);  // w
  EXPECT_EQ(action_token(4), 49);  // r
  EXPECT_EQ(greedy_token(false, false, false, false), 50);
  EXPECT_EQ(greedy_token(true, false, true, false), 60);  // "1010": up and left improve
  EXPECT_EQ(greedy_token(true, true, true, true), 65);
  EXPECT_EQ(kTokPad, 66);
  EXPECT_EQ(kVocabSize, 67);
  EXPECT_TRUE(greedy_bit(60, 1));
  EXPECT_FALSE(greedy_bit(60, 2));
  EXPECT_TRUE(greedy_bit(60, 3));
  EXPECT_FALSE(greedy_bit(60, 4));
  EXPECT_EQ(clamp_value(-33), -20);
  EXPECT_EQ(clamp_value(7), 7);
}

TEST(Vocab, LayoutOffsets) {
  EXPECT_EQ(window_pos(0, 0), 60);
  EXPECT_EQ(window_pos(-5, -5), 0);
  EXPECT_EQ(window_pos(5, 5), 120);
  EXPECT_EQ(window_pos(-5, 4), 9);
  EXPECT_EQ(block_pos(0, 0), 121);
  EXPECT_EQ(block_pos(12, kOffGreedy), 250);
  EXPECT_EQ(kPadsBegin, 251);
  EXPECT_EQ(kOwnLastActionPos, 129);
}
