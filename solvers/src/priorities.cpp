#include "mapfw/solvers/priorities.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mapfw {

Priorities::Priorities(const Grid& grid, const Instance& inst, const AgentDistances& dist)
    : values_(inst.size()) {
  const double scale = 1.0 / static_cast<double>(grid.free_count() + 1);
  for (int i = 0; i < inst.size(); ++i) values_[i] = static_cast<double>(dist.get(i, inst.starts[i])) * scale;
}

void Priorities::advance(const Config& config, const std::vector<CellId>& goals) {
  for (size_t i = 0; i < values_.size(); ++i) {
    if (config[i] == kNoCell) continue;
    if (config[i] == goals[i]) {
      values_[i] -= std::floor(values_[i]);
    } else {
      values_[i] += 1.0;
    }
  }
}

void Priorities::sorted_order(std::vector<int>& order) const {
  order.resize(values_.size());
  std::iota(order.begin(), order.end(), 0);
  // Ties by index: the same order a stable sort gives, without its scratch
  // buffer (one allocation per search node).
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return values_[a] != values_[b] ? values_[a] > values_[b] : a < b;
  });
}

}  // namespace mapfw
