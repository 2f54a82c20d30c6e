#include "mapfw/solvers/priorities.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mapfw::solvers {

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

bool Priorities::before(int a, int b) const {
  // Ties by index: a strict total order, so the sorted order is unique.
  return values_[a] != values_[b] ? values_[a] > values_[b] : a < b;
}

void Priorities::sorted_order(std::vector<int>& order) const {
  order.resize(values_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return before(a, b); });
}

void Priorities::advance(const Config& config, const std::vector<CellId>& goals, std::vector<int>& order) {
  // After a step, agents off their goals (value + 1, so >= 1) come before agents
  // on them (the fractional part, < 1). Adding 1 keeps the relative order of
  // the first group, and agents on their goals with a value already below 1
  // keep theirs, so only agents that just dropped to their fraction need a
  // place: they are sorted and merged in.
  if (order.size() != values_.size() || std::find(config.begin(), config.end(), kNoCell) != config.end()) {
    advance(config, goals);  // no usable order, or an absent agent keeps its value: no shortcut
    sorted_order(order);
    return;
  }
  thread_local std::vector<int> off, stay, dropped;
  off.clear();
  stay.clear();
  dropped.clear();
  for (int i : order) {
    double& v = values_[i];
    if (config[i] != goals[i]) {
      v += 1.0;
      off.push_back(i);
    } else if (v >= 1.0) {
      v -= std::floor(v);
      dropped.push_back(i);
    } else {
      stay.push_back(i);
    }
  }
  const auto cmp = [&](int a, int b) { return before(a, b); };
  std::sort(dropped.begin(), dropped.end(), cmp);
  auto out = std::copy(off.begin(), off.end(), order.begin());
  std::merge(stay.begin(), stay.end(), dropped.begin(), dropped.end(), out, cmp);
  // Rounding could in principle merge two values (x + 1 == y + 1 for x != y):
  // then the full sort decides, so the result always equals sorted_order().
  for (size_t k = 1; k < order.size(); ++k) {
    if (!before(order[k - 1], order[k])) {
      std::sort(order.begin(), order.end(), cmp);
      return;
    }
  }
}

}  // namespace mapfw::solvers
