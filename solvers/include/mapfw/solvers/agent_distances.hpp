#pragma once
// Per-agent view of the core's lazy distance tables: agent i's table is the
// one of its goal in the DistanceCache it is given, so that the solvers, the
// tokenizer and a shield handed the same cache never compute a BFS twice.
#include <memory>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/solvers/deadline.hpp"

namespace mapfw::solvers {

class AgentDistances {
 public:
  // `cache` is of the instance's map.
  AgentDistances(std::shared_ptr<DistanceCache> cache, const Instance& inst);
  // With a cache of its own.
  AgentDistances(const Grid& grid, const Instance& inst);
  // BFS distance from cell v to agent i's goal (kUnreachable if none).
  int get(int agent, CellId v) const { return tables_[agent]->get(v); }
  // Starts loading agent's entry for v (see DistanceTable::prefetch).
  void prefetch(int agent, CellId v) const { tables_[agent]->prefetch(v); }
  int agents() const { return static_cast<int>(tables_.size()); }
  // Σ and max over agents of dist(start, goal): the usual lower bounds.
  long soc_lower_bound(const Instance& inst) const;
  int makespan_lower_bound(const Instance& inst) const;
  // Both bounds at once, giving up (false) when the deadline passes: on big
  // maps these first queries run most of every agent's lazy BFS.
  bool lower_bounds(const Instance& inst, const Deadline& deadline, long& soc, int& makespan) const;

 private:
  std::shared_ptr<DistanceCache> cache_;
  std::vector<const DistanceTable*> tables_;
};

}  // namespace mapfw::solvers
