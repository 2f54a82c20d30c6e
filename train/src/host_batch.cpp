// Rows -> network inputs and world-model targets, through the tokens layer's
// sre_features and world_targets (never re-implemented here).
#include "mapfw/train/host_batch.hpp"

#include "mapfw/core/errors.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/tokens/world_targets.hpp"

namespace mapfw::train {

namespace {

void check_row(const Row& row, const std::string& source, int64_t index) {
  const auto bad = [&](const char* field, int position, int value) {
    throw InputError(source, 0,
                     "row " + std::to_string(index) + ": " + field + "[" + std::to_string(position) +
                         "] = " + std::to_string(value) + " is outside the vocabulary of " +
                         std::to_string(tokens::kVocabSize) + " tokens");
  };
  for (int p = 0; p < tokens::kSeqLen; ++p) {
    if (row.obs[p] >= tokens::kVocabSize) bad("obs", p, row.obs[p]);
    if (row.next[p] >= tokens::kVocabSize) bad("next_obs", p, row.next[p]);
  }
  if (row.action > 4) {
    throw InputError(source, 0,
                     "row " + std::to_string(index) + ": action " + std::to_string(row.action) + " is not in 0..4");
  }
}

}  // namespace

void assemble_batch(std::span<const Row> rows, HostBatch& batch, const std::string& source) {
  constexpr int T = tokens::kSeqLen;
  const auto n = static_cast<int64_t>(rows.size());
  batch.rows = n;
  batch.tokens.resize(n * T);
  batch.sre.resize(n * T * tokens::kSreDims);
  batch.action.resize(n);
  batch.target_logit.resize(n * T);
  batch.region.resize(n * T);
  for (int64_t i = 0; i < n; ++i) {
    const Row& row = rows[i];
    check_row(row, source, i);
    std::copy(row.obs.begin(), row.obs.end(), batch.tokens.begin() + i * T);
    tokens::sre_features(row.obs, std::span<float>(batch.sre).subspan(i * T * tokens::kSreDims, T * tokens::kSreDims));
    tokens::world_targets(row.obs, row.next, std::span<int16_t>(batch.target_logit).subspan(i * T, T),
                          std::span<uint8_t>(batch.region).subspan(i * T, T));
    batch.action[i] = row.action;
  }
}

}  // namespace mapfw::train
