#include "lns_exchange.hpp"

#include <algorithm>

namespace mapfw::solvers::lns {

bool Exchange::rebase(const Solution& plan, long cost) {
  if (cost_ >= 0 && cost >= cost_) return false;
  base_ = plan;
  cost_ = cost;
  ++epoch_;
  base_seq_ = head();
  // Readers on the old epoch rejoin from the new base: none needs older deltas.
  for (size_t& s : seen_) s = std::max(s, base_seq_);
  trim();
  return true;
}

void Exchange::publish(Delta delta) {
  cost_ += delta.cost_change;
  log_.push_back(std::move(delta));
}

void Exchange::trim() {
  const size_t keep_from = std::min(base_seq_, *std::min_element(seen_.begin(), seen_.end()));
  while (first_seq_ < keep_from) {
    log_.pop_front();
    ++first_seq_;
  }
}

}  // namespace mapfw::solvers::lns
