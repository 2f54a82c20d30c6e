#pragma once
// World-model (slow head) targets for a row (o_t, o_{t+1}, a_t) and the two loss
// weightings of SPEC §5. The world head outputs 67 logits at every position;
// each position belongs to a region whose cross-entropy is taken over a slice
// of those logits only. Trainer, engine and tests all take targets from here.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "mapfw/tokens/vocab.hpp"

namespace mapfw::tokens {

enum class Region : uint8_t {
  CostToGo = 0,  // window 0..120: next cost-to-go token, logits 0..43
  Position = 1,  // block offsets 0,1: relative position as a move delta Δ+2, logits 0..4
  Goal = 2,      // block offsets 2,3: next goal offset token, logits 0..43
  History = 3,   // block offsets 4..8: next history token, logits 44..49
  Greedy = 4,    // block offset 9: next greedy-bits token, logits 50..65
  Ignored = 5,   // pads 251..255 and every target that is not supervised
};
inline constexpr int kNumSupervisedRegions = 5;
inline constexpr int kNumRegions = 6;
inline constexpr int kMaxPositionDelta = 2;  // |Δ| > 2 is not a one-step move: ignored
inline constexpr int16_t kIgnoredTarget = -1;

struct LogitSlice {
  int begin = 0, size = 0;
  constexpr bool contains(int logit) const { return logit >= begin && logit < begin + size; }
};
// The logits a region's cross-entropy (and a decoder's argmax/sampling) runs over.
constexpr LogitSlice region_slice(Region r) {
  switch (r) {
    case Region::CostToGo: return {0, kNumNumericTokens};
    case Region::Position: return {0, 2 * kMaxPositionDelta + 1};
    case Region::Goal: return {0, kNumNumericTokens};
    case Region::History: return {kTokNoAction, kNumHistoryTokens};
    case Region::Greedy: return {kTokGreedyBase, kNumGreedyTokens};
    case Region::Ignored: return {0, 0};
  }
  return {0, 0};
}
// The region of a position by layout alone (before checking the target).
constexpr Region layout_region(int position) {
  if (position < kWindowCells) return Region::CostToGo;
  if (position >= kAgentsEnd) return Region::Ignored;
  const int off = (position - kAgentsBegin) % kBlockSize;
  if (off <= kOffRelCol) return Region::Position;
  if (off <= kOffGoalCol) return Region::Goal;
  if (off < kOffGreedy) return Region::History;
  return Region::Greedy;
}
std::string_view region_name(Region r);

// Targets of one or more rows. `obs` and `next` hold n*256 tokens (n rows);
// `target_logit` receives, per position, the index of the correct logit among
// the 67 (always inside region_slice(region)) or kIgnoredTarget; `region`
// receives the Region, Ignored wherever the target is ignored:
//  - the target token is the pad or lies outside the region's slice;
//  - Position: the current or next token is not a value, or |Δ| > 2
//    (the neighbour in slot k of o_{t+1} need not be the one of o_t; a jump
//    larger than one move marks such a change of agent).
// Throws std::invalid_argument on mismatched sizes.
void world_targets(std::span<const uint8_t> obs, std::span<const uint8_t> next,
                   std::span<int16_t> target_logit, std::span<uint8_t> region);

struct WorldTargets {
  std::array<int16_t, kSeqLen> target_logit;
  std::array<Region, kSeqLen> region;
};
WorldTargets world_targets(const Observation& obs, const Observation& next);

// ---- loss weightings (SPEC §5) ----------------------------------------------
// L = kFastLossWeight * L_fast + kSlowLossWeight * L_slow.
inline constexpr float kFastLossWeight = 1.0f;
inline constexpr float kSlowLossWeight = 0.5f;

enum class SlowLossScheme : uint8_t {
  // Paper: L_slow = Σ_tokens w(region)·CE / Σ_tokens w(region), over the valid tokens of the batch.
  TokenWeightedMean,
  // Release: L_slow = Σ_regions w(region)·mean_{valid tokens of region}(CE); empty regions add 0.
  RegionMeanSum,
};
struct SlowLossWeighting {
  std::string_view name;
  SlowLossScheme scheme;
  std::array<float, kNumSupervisedRegions> weight;  // indexed by Region
};
// Paper: map 0.5, real and estimated actions (history, greedy) 1.0, rest (position, goal) 0.5, masked 0.
inline constexpr SlowLossWeighting kPaperWeighting{
    "paper", SlowLossScheme::TokenWeightedMean, {0.5f, 0.5f, 0.5f, 1.0f, 1.0f}};
// Authors' release: cost-to-go 1.0, position 2.0, goal 1.0, history 0.1, greedy 3.0.
inline constexpr SlowLossWeighting kReleaseWeighting{
    "release", SlowLossScheme::RegionMeanSum, {1.0f, 2.0f, 1.0f, 0.1f, 3.0f}};
// The default is the paper's: this project reproduces the paper (docs/tokens.md).
inline constexpr const SlowLossWeighting& kDefaultWeighting = kPaperWeighting;
// "paper" or "release"; throws std::invalid_argument naming the choices otherwise.
const SlowLossWeighting& weighting_by_name(std::string_view name);

// Reference computation of L_slow from per-position cross-entropies `ce`
// (n*256, each taken over its region's slice) and the regions from
// world_targets. The trainer computes the same formula on tensors; tests
// compare the two.
double slow_loss(std::span<const float> ce, std::span<const uint8_t> region, const SlowLossWeighting& w);

}  // namespace mapfw::tokens
