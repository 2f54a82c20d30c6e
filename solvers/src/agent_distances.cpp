#include "mapfw/solvers/agent_distances.hpp"

#include <algorithm>

namespace mapfw::solvers {

AgentDistances::AgentDistances(const Grid& grid, const Instance& inst)
    : AgentDistances(std::make_shared<DistanceCache>(grid), inst) {}

AgentDistances::AgentDistances(std::shared_ptr<DistanceCache> cache, const Instance& inst) : cache_(std::move(cache)) {
  tables_.reserve(inst.goals.size());
  // Tables are only looked up here; their BFS runs lazily on the first queries.
  for (CellId goal : inst.goals) tables_.push_back(&cache_->table(goal));
}

long AgentDistances::soc_lower_bound(const Instance& inst) const {
  long sum = 0;
  for (int i = 0; i < inst.size(); ++i) sum += get(i, inst.starts[i]);
  return sum;
}

int AgentDistances::makespan_lower_bound(const Instance& inst) const {
  int best = 0;
  for (int i = 0; i < inst.size(); ++i) best = std::max(best, get(i, inst.starts[i]));
  return best;
}

bool AgentDistances::lower_bounds(const Instance& inst, const Deadline& deadline, long& soc, int& makespan) const {
  soc = 0;
  makespan = 0;
  for (int i = 0; i < inst.size(); ++i) {
    if ((i & 31) == 0 && deadline.expired()) return false;
    const int d = get(i, inst.starts[i]);
    soc += d;
    makespan = std::max(makespan, d);
  }
  return true;
}

}  // namespace mapfw::solvers
