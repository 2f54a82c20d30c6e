#pragma once
// Space-utilisation guidance (SUO, after Han & Yu ICRA-22 as lacam3 uses it,
// reference/lacam.md §3.5): before the search, every agent gets a nearly
// shortest path (at most dist + margin steps) that avoids the cells and times
// the other agents' paths use. PIBT then tries the next cell of the agent's
// guide path first, which spreads agents over parallel corridors.
#include <cstdint>
#include <utility>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/agent_distances.hpp"
#include "mapfw/solvers/deadline.hpp"
#include "mapfw/solvers/pibt.hpp"

namespace mapfw::solvers {

class Guidance {
 public:
  Guidance(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
           uint64_t seed, int margin = 10);
  // Improves the guide paths pass by pass until the collision count stops
  // falling (at least two passes), reaches zero, max_passes are done, or the
  // clock passes until_ms.
  void build(const Deadline& deadline, double until_ms, int max_passes);
  // The cell after v on agent i's guide path (kNoCell if v is not on it).
  CellId next(int agent, CellId v) const;
  long collisions() const { return collisions_; }
  int passes() const { return passes_; }

 private:
  using Path = std::vector<CellId>;
  void add(const Path& p, int delta);
  int at(int t, CellId v) const { return t < horizon_ ? count_[static_cast<size_t>(t) * cells_ + v] : 0; }
  long plan(int agent, Path& out);
  void index(int agent);

  const Instance& inst_;
  const AgentDistances& dist_;
  const Adjacency& adj_;
  Rng rng_;
  int margin_, cells_, horizon_ = 0, n_;
  std::vector<uint16_t> count_;  // agents per (t, cell) on guide paths
  std::vector<int> park_time_;   // arrival time of the agent whose goal a cell is
  std::vector<uint32_t> closed_;  // per cell: stamp of the A* call that expanded it
  uint32_t stamp_ = 0;
  std::vector<Path> paths_;
  std::vector<long> path_collisions_;
  std::vector<std::vector<std::pair<CellId, CellId>>> next_;  // per agent, sorted (cell, next cell)
  long collisions_ = 0;
  int passes_ = 0;
};

}  // namespace mapfw::solvers
