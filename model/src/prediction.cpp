#include "mapfw/model/prediction.hpp"

#include <algorithm>
#include <cmath>

#include "mapfw/tokens/vocab.hpp"
#include "mapfw/tokens/world_targets.hpp"

namespace mapfw::model {

using namespace mapfw::tokens;

namespace {

std::span<const float> logits_at(std::span<const float> world_logits, int position, LogitSlice slice) {
  return world_logits.subspan(static_cast<size_t>(position) * kVocabSize + slice.begin, slice.size);
}

Token pick_in(std::span<const float> world_logits, int position, LogitSlice slice, Rng* rng) {
  return static_cast<Token>(slice.begin + pick(logits_at(world_logits, position, slice), rng));
}

}  // namespace

int pick(std::span<const float> logits, Rng* rng) {
  const auto best = std::max_element(logits.begin(), logits.end());
  if (!rng) return static_cast<int>(best - logits.begin());
  double total = 0;
  for (float l : logits) total += std::exp(static_cast<double>(l - *best));
  double u = rng->uniform() * total;
  for (size_t i = 0; i < logits.size(); ++i) {
    u -= std::exp(static_cast<double>(logits[i] - *best));
    if (u < 0) return static_cast<int>(i);
  }
  return static_cast<int>(best - logits.begin());  // rounding left a sliver of mass
}

bool slot_present(std::span<const uint8_t> obs, int slot) { return obs[block_pos(slot, kOffRelRow)] != kTokPad; }

void predict_greedy(std::span<const float> world_logits, std::span<const uint8_t> obs, Rng* rng,
                    std::span<uint8_t> out) {
  for (int slot = 1; slot < kMaxAgents; ++slot)
    if (slot_present(obs, slot)) {
      const int p = block_pos(slot, kOffGreedy);
      out[p] = pick_in(world_logits, p, region_slice(Region::Greedy), rng);
    }
}

int inject_greedy(std::span<uint8_t> obs, std::span<const uint8_t> predicted) {
  int replaced = 0;
  for (int slot = 1; slot < kMaxAgents; ++slot) {
    const int p = block_pos(slot, kOffGreedy);
    if (slot_present(obs, slot) && slot_present(predicted, slot) && is_greedy_token(predicted[p])) {
      obs[p] = predicted[p];
      ++replaced;
    }
  }
  return replaced;
}

void predict_observation(std::span<const float> world_logits, std::span<const uint8_t> obs, Rng* rng,
                         std::span<uint8_t> next) {
  std::fill(next.begin(), next.end(), kTokPad);
  for (int p = 0; p < kWindowCells; ++p) next[p] = pick_in(world_logits, p, region_slice(Region::CostToGo), rng);
  const LogitSlice goal_values{0, 2 * kValueLimit + 1};  // a goal offset is a value, never a marker
  for (int slot = 0; slot < kMaxAgents; ++slot) {
    if (!slot_present(obs, slot)) continue;
    for (int off : {kOffRelRow, kOffRelCol}) {
      const int p = block_pos(slot, off);
      const int delta = pick(logits_at(world_logits, p, region_slice(Region::Position)), rng) - kMaxPositionDelta;
      const int current = is_value_token(obs[p]) ? token_value(obs[p]) : 0;
      next[p] = slot == 0 ? kTokValueZero
                          : value_token(std::clamp(current + delta, -kNeighbourRadius, kNeighbourRadius));
    }
    for (int off : {kOffGoalRow, kOffGoalCol}) next[block_pos(slot, off)] = pick_in(world_logits, block_pos(slot, off), goal_values, rng);
    for (int h = 0; h < kHistoryLen; ++h) {
      const int p = block_pos(slot, kOffHistory + h);
      next[p] = pick_in(world_logits, p, region_slice(Region::History), rng);
    }
    const int g = block_pos(slot, kOffGreedy);
    next[g] = pick_in(world_logits, g, region_slice(Region::Greedy), rng);
  }
}

}  // namespace mapfw::model
