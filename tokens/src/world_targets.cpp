// World-model targets and the slow-loss formula; see world_targets.hpp.
#include "mapfw/tokens/world_targets.hpp"

#include <stdexcept>

namespace mapfw::tokens {
namespace {

// One position: target logit or kIgnoredTarget.
int16_t target_at(Region r, Token cur, Token nxt) {
  if (nxt == kTokPad) return kIgnoredTarget;
  if (r == Region::Position) {
    if (!is_value_token(cur) || !is_value_token(nxt)) return kIgnoredTarget;
    const int delta = static_cast<int>(nxt) - static_cast<int>(cur);
    if (delta < -kMaxPositionDelta || delta > kMaxPositionDelta) return kIgnoredTarget;
    return static_cast<int16_t>(delta + kMaxPositionDelta);
  }
  return region_slice(r).contains(nxt) ? static_cast<int16_t>(nxt) : kIgnoredTarget;
}

}  // namespace

std::string_view region_name(Region r) {
  switch (r) {
    case Region::CostToGo: return "cost-to-go";
    case Region::Position: return "position";
    case Region::Goal: return "goal";
    case Region::History: return "history";
    case Region::Greedy: return "greedy";
    case Region::Ignored: return "ignored";
  }
  return "?";
}

void world_targets(std::span<const uint8_t> obs, std::span<const uint8_t> next,
                   std::span<int16_t> target_logit, std::span<uint8_t> region) {
  if (obs.size() % kSeqLen != 0 || obs.size() != next.size() || target_logit.size() != obs.size() ||
      region.size() != obs.size())
    throw std::invalid_argument("world_targets: obs, next, target_logit and region must all hold n*256 entries");
  for (size_t i = 0; i < obs.size(); ++i) {
    const Region layout = layout_region(static_cast<int>(i % kSeqLen));
    const int16_t t = layout == Region::Ignored ? kIgnoredTarget : target_at(layout, obs[i], next[i]);
    target_logit[i] = t;
    region[i] = static_cast<uint8_t>(t == kIgnoredTarget ? Region::Ignored : layout);
  }
}

WorldTargets world_targets(const Observation& obs, const Observation& next) {
  WorldTargets out;
  std::array<uint8_t, kSeqLen> region{};
  world_targets(obs, next, out.target_logit, region);
  for (int p = 0; p < kSeqLen; ++p) out.region[p] = static_cast<Region>(region[p]);
  return out;
}

const SlowLossWeighting& weighting_by_name(std::string_view name) {
  if (name == kPaperWeighting.name) return kPaperWeighting;
  if (name == kReleaseWeighting.name) return kReleaseWeighting;
  throw std::invalid_argument("unknown loss weighting '" + std::string(name) + "' (choices: paper, release)");
}

double slow_loss(std::span<const float> ce, std::span<const uint8_t> region, const SlowLossWeighting& w) {
  if (ce.size() != region.size()) throw std::invalid_argument("slow_loss: ce and region sizes differ");
  std::array<double, kNumSupervisedRegions> sum{}, count{};
  for (size_t i = 0; i < ce.size(); ++i) {
    if (region[i] >= kNumSupervisedRegions) continue;
    sum[region[i]] += ce[i];
    count[region[i]] += 1.0;
  }
  double total = 0.0, norm = 0.0;
  for (int r = 0; r < kNumSupervisedRegions; ++r) {
    if (w.scheme == SlowLossScheme::TokenWeightedMean) {
      total += w.weight[r] * sum[r];
      norm += w.weight[r] * count[r];
    } else if (count[r] > 0) {
      total += w.weight[r] * sum[r] / count[r];
    }
  }
  if (w.scheme == SlowLossScheme::TokenWeightedMean) return norm > 0 ? total / norm : 0.0;
  return total;
}

}  // namespace mapfw::tokens
