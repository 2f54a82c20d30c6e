#pragma once
// Helpers shared by the solver tests: tiny maps from ASCII, instances from
// (row, col) pairs, the validator on every plan, and an independent brute-force
// optimum (Dijkstra over joint configurations) to compare LaCAM* against.
#include <gtest/gtest.h>

#include <map>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "mapfw/core/map_io.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::test {

inline Grid ascii_grid(const std::string& text) { return parse_pogema_ascii(text, "test", "test-map").grid; }

inline Instance make_inst(const Grid& g, const std::vector<std::pair<Cell, Cell>>& agents) {
  Instance inst;
  for (const auto& [s, t] : agents) {
    inst.starts.push_back(g.id(s));
    inst.goals.push_back(g.id(t));
  }
  return inst;
}

// Every solved result must be a valid plan; unsolved results carry none.
inline void expect_valid(const Grid& g, const Instance& inst, const solvers::SolveResult& r) {
  if (!r.solved()) {
    EXPECT_TRUE(r.solution.empty());
    return;
  }
  const auto violations = validate_solution(g, inst, r.solution);
  EXPECT_TRUE(violations.empty()) << (violations.empty() ? "" : violations.front().message);
  const PlanCost c = plan_cost(inst, r.solution);
  EXPECT_EQ(c.soc, r.cost.soc);
  EXPECT_EQ(c.sum_of_loss, r.cost.sum_of_loss);
  EXPECT_EQ(c.makespan, r.cost.makespan);
  EXPECT_GE(r.cost.soc, r.soc_lb);
  EXPECT_GE(r.cost.makespan, r.makespan_lb);
}

// Optimal sum-of-loss (-1 if unsolvable) by Dijkstra over all joint
// configurations; only for a handful of agents on tiny maps.
inline long brute_force_sum_of_loss(const Grid& g, const Instance& inst) {
  const int n = inst.size();
  using State = std::vector<CellId>;
  std::map<State, long> best;
  using Item = std::pair<long, State>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  best[inst.starts] = 0;
  open.push({0, inst.starts});
  while (!open.empty()) {
    auto [d, s] = open.top();
    open.pop();
    if (d != best[s]) continue;
    if (s == inst.goals) return d;
    // Enumerate all joint moves (5^n), keep the conflict-free ones.
    std::vector<int> choice(n, 0);
    while (true) {
      State next(n);
      bool ok = true;
      for (int i = 0; i < n && ok; ++i) {
        next[i] = g.move(s[i], static_cast<Action>(choice[i]));
        ok = next[i] != kNoCell;
      }
      for (int i = 0; i < n && ok; ++i)
        for (int j = i + 1; j < n && ok; ++j)
          ok = next[i] != next[j] && !(next[i] == s[j] && next[j] == s[i]);
      if (ok) {
        long cost = d;
        for (int i = 0; i < n; ++i) cost += !(s[i] == inst.goals[i] && next[i] == inst.goals[i]);
        auto it = best.find(next);
        if (it == best.end() || cost < it->second) {
          best[next] = cost;
          open.push({cost, next});
        }
      }
      int k = 0;
      while (k < n && ++choice[k] == kNumActions) choice[k++] = 0;
      if (k == n) break;
    }
  }
  return -1;
}

}  // namespace mapfw::test
