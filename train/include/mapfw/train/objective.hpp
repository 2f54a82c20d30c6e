#pragma once
// The training objective L = L_fast + 0.5 L_slow (SPEC §5, paper §Model Training):
// L_fast is the cross-entropy of the 5 action logits; L_slow combines per-position
// cross-entropies of the world head, each over its region's slice of the 67 logits
// (mapfw::tokens::region_slice), with one of the two weightings of
// mapfw::tokens (the paper's token-weighted mean or the release's sum of region means).
#include <array>

#include <torch/torch.h>

#include "mapfw/tokens/world_targets.hpp"
#include "mapfw/train/net.hpp"

namespace mapfw::train {

// One batch on the device, as the objective and the network read it.
struct DeviceBatch {
  torch::Tensor tokens;        // int64 [B, 256]
  torch::Tensor sre;           // float [B, 256, 3]
  torch::Tensor action;        // int64 [B]
  torch::Tensor target_logit;  // int64 [B, 256], -1 where ignored
  torch::Tensor region;        // int64 [B, 256], tokens::Region values
  int64_t size() const { return tokens.size(0); }
};

struct LossTerms {
  torch::Tensor total;  // the scalar that is differentiated
  torch::Tensor fast;   // L_fast
  torch::Tensor slow;   // L_slow
  // Mean cross-entropy of each supervised region (for logs; zero where a region is empty).
  std::array<torch::Tensor, tokens::kNumSupervisedRegions> region_ce;
  torch::Tensor correct;  // number of rows whose argmax action is the expert's (int64 scalar)
};

class Objective {
 public:
  explicit Objective(const tokens::SlowLossWeighting& weighting, torch::Device device = torch::kCPU);
  LossTerms operator()(const NetOutput& output, const DeviceBatch& batch) const;
  // Cross-entropy per position, each over its region's slice ([B, 256], 0 where ignored).
  torch::Tensor position_ce(const torch::Tensor& world_logits, const DeviceBatch& batch) const;
  const tokens::SlowLossWeighting& weighting() const { return weighting_; }

 private:
  const tokens::SlowLossWeighting& weighting_;
  torch::Tensor slice_mask_;     // [kNumRegions, 67]: 0 inside the region's slice, -inf outside
  torch::Tensor region_weight_;  // [kNumRegions]: the weighting's weights, 0 for Ignored
};

}  // namespace mapfw::train
