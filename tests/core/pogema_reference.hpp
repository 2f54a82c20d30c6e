#pragma once
// A literal transcription of POGEMA's `soft` procedure (reference/pogema.md §1.5):
// claim map of lists, a swap pass that reverts one agent of each opposing pair,
// then a reverse-index scan that reverts every agent whose target is contested or
// blocked, each revert re-claiming its own cell and cascading to whoever else
// claims it. Slow on purpose: it is the oracle for the simulator's O(n)
// resolver (differential test) and the baseline of its benchmark.
#include <map>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw::test {

inline std::vector<CellId> pogema_soft_step(const Grid& g, const std::vector<CellId>& pos, const std::vector<Action>& actions) {
  const int n = static_cast<int>(pos.size());
  std::vector<CellId> target(n);
  std::vector<bool> blocked(n, false);
  std::map<CellId, std::vector<int>> claims;
  for (int i = 0; i < n; ++i) {
    const Cell c = g.cell(pos[i]);
    const int r = c.row + kActionDRow[actions[i]], col = c.col + kActionDCol[actions[i]];
    if (g.is_free(r, col)) {
      target[i] = g.id(r, col);
    } else {
      target[i] = -1 - i;  // a unique pseudo-cell standing for "obstacle / off the map"
      blocked[i] = true;
    }
    claims[target[i]].push_back(i);
  }
  std::vector<int> cascade;
  auto revert = [&](int i) {
    cascade.assign(1, i);
    while (!cascade.empty()) {
      const int k = cascade.back();
      cascade.pop_back();
      if (target[k] == pos[k]) continue;
      auto& old = claims[target[k]];
      old.erase(std::find(old.begin(), old.end(), k));
      target[k] = pos[k];
      blocked[k] = false;
      auto& mine = claims[pos[k]];
      mine.push_back(k);
      for (int other : mine)
        if (other != k && target[other] != pos[other]) cascade.push_back(other);
    }
  };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (target[i] == pos[j] && target[j] == pos[i] && pos[i] != pos[j]) revert(i);
  for (int i = n - 1; i >= 0; --i)
    if (blocked[i] || claims[target[i]].size() > 1) revert(i);
  return target;
}

}  // namespace mapfw::test
