// World-model targets per region and both slow-loss weightings, hand-worked.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "mapfw/tokens/world_targets.hpp"

using namespace mapfw::tokens;

namespace {
Observation all_pads() {
  Observation obs;
  obs.fill(kTokPad);
  return obs;
}
}  // namespace

TEST(WorldTargets, LayoutRegionsAndSlices) {
  EXPECT_EQ(layout_region(0), Region::CostToGo);
  EXPECT_EQ(layout_region(120), Region::CostToGo);
  EXPECT_EQ(layout_region(121), Region::Position);
  EXPECT_EQ(layout_region(122), Region::Position);
  EXPECT_EQ(layout_region(123), Region::Goal);
  EXPECT_EQ(layout_region(124), Region::Goal);
  EXPECT_EQ(layout_region(125), Region::History);
  EXPECT_EQ(layout_region(129), Region::History);
  EXPECT_EQ(layout_region(130), Region::Greedy);
  EXPECT_EQ(layout_region(250), Region::Greedy);
  EXPECT_EQ(layout_region(251), Region::Ignored);
  EXPECT_EQ(region_slice(Region::CostToGo).begin, 0);
  EXPECT_EQ(region_slice(Region::CostToGo).size, 44);
  EXPECT_EQ(region_slice(Region::Position).size, 5);
  EXPECT_EQ(region_slice(Region::History).begin, 44);
  EXPECT_EQ(region_slice(Region::History).size, 6);
  EXPECT_EQ(region_slice(Region::Greedy).begin, 50);
  EXPECT_EQ(region_slice(Region::Greedy).size, 16);
}

TEST(WorldTargets, EachRegionRule) {
  Observation o = all_pads(), n = all_pads();
  // Cost-to-go: next token taken as is (numeric ids 0..43).
  o[0] = kTokBlocked;
  n[0] = kTokBlocked;
  o[1] = value_token(3);
  n[1] = kTokAbove;
  // Slot 0, the observer: position stays (0,0) -> Δ = 0 -> class 2.
  const int s0 = block_pos(0, 0);
  o[s0] = n[s0] = value_token(0);
  o[s0 + 1] = n[s0 + 1] = value_token(0);
  o[s0 + kOffGoalRow] = value_token(4);
  n[s0 + kOffGoalRow] = value_token(3);
  o[s0 + kOffGoalCol] = n[s0 + kOffGoalCol] = value_token(-20);
  for (int i = 0; i < kHistoryLen; ++i) o[s0 + kOffHistory + i] = kTokNoAction;
  for (int i = 0; i < kHistoryLen - 1; ++i) n[s0 + kOffHistory + i] = kTokNoAction;
  n[kOwnLastActionPos] = action_token(2);
  o[s0 + kOffGreedy] = greedy_token(false, true, false, false);
  n[s0 + kOffGreedy] = greedy_token(false, false, false, false);
  // Slot 1 moves relative to the observer by (-1, +2): both deltas kept.
  const int s1 = block_pos(1, 0);
  o[s1] = value_token(2);
  n[s1] = value_token(1);
  o[s1 + 1] = value_token(-3);
  n[s1 + 1] = value_token(-1);
  // Slot 2: a jump of 4 (another agent took the slot) is ignored; a newly
  // present agent (pad before) is ignored; a vanished one (pad after) too.
  const int s2 = block_pos(2, 0);
  o[s2] = value_token(-4);
  n[s2] = value_token(0);
  o[s2 + 1] = kTokPad;
  n[s2 + 1] = value_token(1);
  const int s3 = block_pos(3, 0);
  o[s3] = value_token(1);
  n[s3] = kTokPad;

  const WorldTargets t = world_targets(o, n);
  EXPECT_EQ(t.target_logit[0], kTokBlocked);
  EXPECT_EQ(t.region[0], Region::CostToGo);
  EXPECT_EQ(t.target_logit[1], kTokAbove);
  EXPECT_EQ(t.target_logit[s0], 2);
  EXPECT_EQ(t.region[s0], Region::Position);
  EXPECT_EQ(t.target_logit[s0 + kOffGoalRow], value_token(3));
  EXPECT_EQ(t.region[s0 + kOffGoalRow], Region::Goal);
  EXPECT_EQ(t.target_logit[s0 + kOffGoalCol], value_token(-20));
  EXPECT_EQ(t.target_logit[s0 + kOffHistory], kTokNoAction);
  EXPECT_EQ(t.target_logit[kOwnLastActionPos], action_token(2));
  EXPECT_EQ(t.region[kOwnLastActionPos], Region::History);
  EXPECT_EQ(t.target_logit[s0 + kOffGreedy], kTokGreedyBase);
  EXPECT_EQ(t.region[s0 + kOffGreedy], Region::Greedy);
  EXPECT_EQ(t.target_logit[s1], 1);      // Δ = -1
  EXPECT_EQ(t.target_logit[s1 + 1], 4);  // Δ = +2
  EXPECT_EQ(t.target_logit[s2], kIgnoredTarget);
  EXPECT_EQ(t.region[s2], Region::Ignored);
  EXPECT_EQ(t.target_logit[s2 + 1], kIgnoredTarget);
  EXPECT_EQ(t.target_logit[s3], kIgnoredTarget);
  // Pads of o_{t+1} and the 5 trailing pads are never supervised.
  EXPECT_EQ(t.region[block_pos(5, 3)], Region::Ignored);
  for (int p = kPadsBegin; p < kSeqLen; ++p) EXPECT_EQ(t.region[p], Region::Ignored);
  // Every supervised target lies in its region's slice.
  for (int p = 0; p < kSeqLen; ++p)
    if (t.region[p] != Region::Ignored) {
      EXPECT_TRUE(region_slice(t.region[p]).contains(t.target_logit[p])) << p;
    }
}

TEST(WorldTargets, OutOfSliceTokensAreIgnored) {
  Observation o = all_pads(), n = all_pads();
  n[5] = kTokNoAction;                        // not a cost-to-go token
  n[block_pos(0, kOffHistory)] = value_token(1);  // not a history token
  n[block_pos(0, kOffGreedy)] = action_token(1);  // not greedy bits
  const WorldTargets t = world_targets(o, n);
  EXPECT_EQ(t.target_logit[5], kIgnoredTarget);
  EXPECT_EQ(t.target_logit[block_pos(0, kOffHistory)], kIgnoredTarget);
  EXPECT_EQ(t.target_logit[block_pos(0, kOffGreedy)], kIgnoredTarget);
}

TEST(WorldTargets, BatchesAndRejectsMismatchedSizes) {
  std::vector<uint8_t> o(2 * kSeqLen, kTokPad), n(2 * kSeqLen, kTokPad);
  n[kSeqLen + 3] = value_token(5);
  std::vector<int16_t> logit(2 * kSeqLen);
  std::vector<uint8_t> region(2 * kSeqLen);
  world_targets(o, n, logit, region);
  EXPECT_EQ(logit[3], kIgnoredTarget);
  EXPECT_EQ(logit[kSeqLen + 3], value_token(5));
  std::vector<int16_t> short_logit(kSeqLen);
  EXPECT_THROW(world_targets(o, n, short_logit, region), std::invalid_argument);
}

TEST(WorldTargets, SlowLossWeightings) {
  // Two cost-to-go tokens (CE 1 and 3), one history token (CE 2), one greedy (CE 4), one ignored (CE 100).
  const std::vector<float> ce = {1, 3, 2, 4, 100};
  const std::vector<uint8_t> region = {0, 0, 3, 4, 5};
  // Paper: (0.5*1 + 0.5*3 + 1*2 + 1*4) / (0.5 + 0.5 + 1 + 1) = 8 / 3.
  EXPECT_NEAR(slow_loss(ce, region, kPaperWeighting), 8.0 / 3.0, 1e-9);
  // Release: 1.0*mean(1,3) + 0.1*2 + 3.0*4 = 2 + 0.2 + 12.
  EXPECT_NEAR(slow_loss(ce, region, kReleaseWeighting), 14.2, 1e-6);
  EXPECT_EQ(&weighting_by_name("paper"), &kPaperWeighting);
  EXPECT_EQ(&weighting_by_name("release"), &kReleaseWeighting);
  EXPECT_EQ(&kDefaultWeighting, &kPaperWeighting);
  EXPECT_THROW(weighting_by_name("other"), std::invalid_argument);
  EXPECT_EQ(kSlowLossWeight, 0.5f);
}
