// L = L_fast + 0.5 L_slow on tensors. The reference formula is
// mapfw::tokens::slow_loss; tests/train compares the two on hand-made rows.
#include "mapfw/train/objective.hpp"

#include <limits>

namespace mapfw::train {

using tokens::Region;

Objective::Objective(const tokens::SlowLossWeighting& weighting, torch::Device device) : weighting_(weighting) {
  const float minus_inf = -std::numeric_limits<float>::infinity();
  auto mask = torch::zeros({tokens::kNumRegions, tokens::kVocabSize});
  auto weight = torch::zeros({tokens::kNumRegions});
  for (int r = 0; r < tokens::kNumSupervisedRegions; ++r) {
    const auto slice = tokens::region_slice(static_cast<Region>(r));
    mask[r].fill_(minus_inf);
    mask[r].narrow(0, slice.begin, slice.size).fill_(0.0f);
    weight[r] = weighting.weight[r];
  }
  // Ignored positions keep an all-zero mask row so their (unused) cross-entropy stays finite.
  slice_mask_ = mask.to(device);
  region_weight_ = weight.to(device);
}

torch::Tensor Objective::position_ce(const torch::Tensor& world_logits, const DeviceBatch& batch) const {
  auto logits = world_logits.to(torch::kFloat32) + slice_mask_.index_select(0, batch.region.flatten())
                                                        .view({batch.size(), tokens::kSeqLen, tokens::kVocabSize});
  auto log_probs = torch::log_softmax(logits, -1);
  auto target = batch.target_logit.clamp_min(0).unsqueeze(-1);
  auto ce = -log_probs.gather(-1, target).squeeze(-1);
  auto supervised = batch.region.lt(tokens::kNumSupervisedRegions) & batch.target_logit.ge(0);
  return ce * supervised.to(torch::kFloat32);
}

LossTerms Objective::operator()(const NetOutput& output, const DeviceBatch& batch) const {
  LossTerms terms;
  auto fast_logits = output.fast_logits.to(torch::kFloat32);
  terms.fast = torch::nn::functional::cross_entropy(fast_logits, batch.action);
  terms.correct = fast_logits.argmax(-1).eq(batch.action).sum();

  auto ce = position_ce(output.world_logits, batch);
  auto supervised = batch.region.lt(tokens::kNumSupervisedRegions) & batch.target_logit.ge(0);
  auto region_sums = torch::zeros({tokens::kNumRegions}, ce.options()).index_add_(0, batch.region.flatten(),
                                                                                  ce.flatten());
  auto region_counts = torch::zeros({tokens::kNumRegions}, ce.options())
                           .index_add_(0, batch.region.flatten(), supervised.flatten().to(torch::kFloat32));
  auto region_means = region_sums / region_counts.clamp_min(1.0f);
  for (int r = 0; r < tokens::kNumSupervisedRegions; ++r) terms.region_ce[r] = region_means[r];

  if (weighting_.scheme == tokens::SlowLossScheme::TokenWeightedMean) {
    auto w = region_weight_.index_select(0, batch.region.flatten()) * supervised.flatten().to(torch::kFloat32);
    terms.slow = (w * ce.flatten()).sum() / w.sum().clamp_min(1e-12f);
  } else {
    terms.slow = (region_means * region_weight_).sum();
  }
  terms.total = tokens::kFastLossWeight * terms.fast + tokens::kSlowLossWeight * terms.slow;
  return terms;
}

}  // namespace mapfw::train
