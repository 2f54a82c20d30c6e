// On-policy rows: deduplication by (observation, action) and the per-class cap.
#include "mapfw/tokens/ddg.hpp"

#include <stdexcept>

namespace mapfw::tokens {

RowFilter::Verdict RowFilter::offer(std::span<const uint8_t> obs, uint8_t action) {
  if (obs.size() != kSeqLen || action > 4) throw std::invalid_argument("row filter: a row is 256 tokens and an action 0..4");
  // Capped rows are not remembered: a later copy of one is capped again, never kept.
  if (max_per_action_ > 0 && kept_[action] >= max_per_action_) return Verdict::Capped;
  std::string key(reinterpret_cast<const char*>(obs.data()), obs.size());
  key.push_back(static_cast<char>(action));
  if (!seen_.insert(std::move(key)).second) return Verdict::Duplicate;
  ++kept_[action];
  return Verdict::Kept;
}

}  // namespace mapfw::tokens
