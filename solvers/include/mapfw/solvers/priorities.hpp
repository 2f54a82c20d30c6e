#pragma once
// PIBT priorities (reference/lacam.md §3.2, §4): start at dist(start)/|V| so
// that the fractional part breaks ties by initial distance forever; +1 per
// step off the goal, back to the fractional part on the goal. `order` lists
// agents by decreasing priority (ties by index, for determinism).
#include <vector>

#include "mapfw/core/plan.hpp"
#include "mapfw/solvers/agent_distances.hpp"

namespace mapfw::solvers {

class Priorities {
 public:
  Priorities() = default;
  Priorities(const Grid& grid, const Instance& inst, const AgentDistances& dist);
  // The priorities after a step that reached `config` (absent agents: kNoCell, unchanged).
  void advance(const Config& config, const std::vector<CellId>& goals);
  const std::vector<double>& values() const { return values_; }
  std::vector<double>& values() { return values_; }
  // Agents by decreasing priority.
  void sorted_order(std::vector<int>& order) const;
  // advance(), and `order` (the sorted order before it) becomes the sorted order
  // after it, the same as sorted_order() gives, in O(N + m log m) for m agents
  // that reached their goals instead of a full sort (LaCAM* does this per node).
  void advance(const Config& config, const std::vector<CellId>& goals, std::vector<int>& order);

 private:
  bool before(int a, int b) const;  // a has the higher priority
  std::vector<double> values_;
};

}  // namespace mapfw::solvers
