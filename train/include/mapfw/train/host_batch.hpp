#pragma once
// A batch of rows turned into the network's inputs and targets, in host memory:
// tokens, SRE features (tokens::sre_features) and world-model targets
// (tokens::world_targets), compact types so that copies to a GPU stay small.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mapfw/train/rows.hpp"

namespace mapfw::train {

struct HostBatch {
  int64_t rows = 0;
  std::vector<uint8_t> tokens;        // rows x 256, o_t
  std::vector<float> sre;             // rows x 256 x 3
  std::vector<uint8_t> action;        // rows
  std::vector<int16_t> target_logit;  // rows x 256, tokens::kIgnoredTarget where ignored
  std::vector<uint8_t> region;        // rows x 256, tokens::Region
};

// Checks every row (ids < 67 in o_t and o_{t+1}, action < 5) and fills `batch`.
// Throws mapfw::InputError naming `source` and the row on the first bad one.
void assemble_batch(std::span<const Row> rows, HostBatch& batch, const std::string& source = "batch");

}  // namespace mapfw::train
