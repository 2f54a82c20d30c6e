// SRE inputs for hand-worked positions.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "mapfw/tokens/sre.hpp"
#include "mapfw/tokens/vocab.hpp"

using namespace mapfw::tokens;

namespace {
std::vector<float> features(const Observation& obs) {
  std::vector<float> out(kSeqLen * kSreDims, -99.0f);
  sre_features(obs, out);
  return out;
}
void expect_triple(const std::vector<float>& f, int p, double r, double s, double c) {
  EXPECT_NEAR(f[p * 3 + 0], r, 1e-5) << "position " << p;
  EXPECT_NEAR(f[p * 3 + 1], s, 1e-5) << "position " << p;
  EXPECT_NEAR(f[p * 3 + 2], c, 1e-5) << "position " << p;
}
Observation all_pads() {
  Observation obs;
  obs.fill(kTokPad);
  return obs;
}
}  // namespace

TEST(Sre, WindowCellsUseTheirFixedOffset) {
  Observation obs = all_pads();
  for (int k = 0; k < kWindowCells; ++k) obs[k] = kTokBlocked;
  const auto f = features(obs);
  const double h = std::sqrt(0.5);
  expect_triple(f, window_pos(-5, -5), std::sqrt(50.0), -h, -h);  // θ = atan2(-5, -5) = -3π/4
  expect_triple(f, window_pos(0, 0), 0, 0, 1);                    // atan2(0, 0) = 0
  expect_triple(f, window_pos(-5, 0), 5, 0, -1);                  // θ = π
  expect_triple(f, window_pos(0, 3), 3, 1, 0);                    // θ = π/2
  // Independent of the token values.
  obs[window_pos(0, 3)] = value_token(7);
  EXPECT_EQ(features(obs), f);
}

TEST(Sre, AgentBlockUsesPositionGoalAndDisplacement) {
  Observation obs = all_pads();
  const int b = block_pos(1, 0);
  obs[b + kOffRelRow] = value_token(2);
  obs[b + kOffRelCol] = value_token(-1);
  obs[b + kOffGoalRow] = value_token(3);
  obs[b + kOffGoalCol] = value_token(4);
  for (int i = 0; i < kHistoryLen; ++i) obs[b + kOffHistory + i] = action_token(0);
  obs[b + kOffGreedy] = greedy_token(false, true, false, false);
  const auto f = features(obs);
  expect_triple(f, b + 0, std::sqrt(5.0), -1 / std::sqrt(5.0), 2 / std::sqrt(5.0));
  expect_triple(f, b + 1, std::sqrt(5.0), -1 / std::sqrt(5.0), 2 / std::sqrt(5.0));
  expect_triple(f, b + 2, 5, 0.8, 0.6);
  expect_triple(f, b + 3, 5, 0.8, 0.6);
  for (int off = kOffHistory; off <= kOffGreedy; ++off)  // displacement (1, 5)
    expect_triple(f, b + off, std::sqrt(26.0), 5 / std::sqrt(26.0), 1 / std::sqrt(26.0));
  // An absent agent (pad block) sits at the origin; the pads get zeros.
  for (int off = 0; off < kBlockSize; ++off) expect_triple(f, block_pos(2, off), 0, 0, 1);
  for (int p = kPadsBegin; p < kSeqLen; ++p) expect_triple(f, p, 0, 0, 0);
  EXPECT_FALSE(sre_applies(kPadsBegin));
  EXPECT_TRUE(sre_applies(kPadsBegin - 1));
}

// The authors' release feeds offsets 4..9 the agent's position (imported release
// checkpoints were trained on that); the rest is the same.
TEST(Sre, ReleaseConventionUsesThePositionAtHistoryAndGreedyOffsets) {
  Observation obs = all_pads();
  const int b = block_pos(1, 0);
  obs[b + kOffRelRow] = value_token(2);
  obs[b + kOffRelCol] = value_token(-1);
  obs[b + kOffGoalRow] = value_token(3);
  obs[b + kOffGoalCol] = value_token(4);
  std::vector<float> paper(kSeqLen * kSreDims), release(kSeqLen * kSreDims);
  sre_features(obs, paper);
  sre_features(obs, release, SreConvention::Release);
  for (int off = kOffHistory; off <= kOffGreedy; ++off)  // position (2, -1)
    expect_triple(release, b + off, std::sqrt(5.0), -1 / std::sqrt(5.0), 2 / std::sqrt(5.0));
  for (int p = 0; p < kSeqLen; ++p) {
    const int off = p >= kWindowCells && p < kPadsBegin ? (p - kWindowCells) % kBlockSize : -1;
    if (off >= kOffHistory) continue;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(paper[p * 3 + k], release[p * 3 + k]) << p;
  }
}

TEST(Sre, RejectsBadInput) {
  Observation obs = all_pads();
  std::vector<float> out(kSeqLen * kSreDims);
  std::vector<float> short_out(10);
  EXPECT_THROW(sre_features(obs, short_out), std::invalid_argument);
  EXPECT_THROW(sre_features(std::span<const uint8_t>(obs.data(), 100), out), std::invalid_argument);
  obs[7] = kVocabSize;
  EXPECT_THROW(sre_features(obs, out), std::invalid_argument);
}
