#pragma once
// Space-time occupancy of agent paths, for replanning a few agents around all
// the others (the LNS refiner), and a space-time A* over it. A path ends at its
// agent's goal, where the agent then stays forever ("parked").
#include <cstdint>
#include <queue>
#include <vector>

#include "mapfw/solvers/agent_distances.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "state_set.hpp"

namespace mapfw::lns {

using Path = std::vector<CellId>;  // path[t] for t = 0 .. arrival time

class Reservations {
 public:
  explicit Reservations(int cells) : cells_(cells), parked_since_(cells, kNever), parked_agent_(cells, -1) {}
  void add(int agent, const Path& path);
  void remove(int agent, const Path& path);
  // The agent at v at time t (-1 if none).
  int agent_at(int t, CellId v) const {
    if (t < horizon_) {
      const int a = occ_[static_cast<size_t>(t) * cells_ + v];
      if (a >= 0) return a;
    }
    return t >= parked_since_[v] ? parked_agent_[v] : -1;
  }
  // Moving u -> v between t and t+1 causes no vertex and no swap conflict.
  bool move_allowed(int t, CellId u, CellId v) const {
    if (agent_at(t + 1, v) >= 0) return false;
    if (u == v) return true;
    const int b = agent_at(t, v);
    return b < 0 || agent_at(t + 1, u) != b;
  }
  // Earliest time from which v is never used again (kNever if someone parks there).
  int free_forever_from(CellId v) const;
  int horizon() const { return horizon_; }
  static constexpr int kNever = 1 << 30;

 private:
  void grow(int horizon);
  int cells_;
  int horizon_ = 0;
  std::vector<int32_t> occ_;  // horizon_ rows of cells_ entries, -1 = free
  std::vector<int> parked_since_, parked_agent_;
};

// Minimises the arrival time after which the agent rests on its goal. Returns
// an empty path if none arrives by max_arrival within the expansion budget.
class SpaceTimeAstar {
 public:
  SpaceTimeAstar(const Adjacency& adjacency, int cells) : adj_(adjacency), cells_(cells) {}
  Path plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res, int max_arrival,
            long max_expansions);

 private:
  struct Node {
    CellId v;
    int t;
    int parent;
  };
  struct Entry {
    int f, t, node;
    bool operator<(const Entry& o) const { return f != o.f ? f > o.f : t < o.t; }  // min f, then max t
  };
  const Adjacency& adj_;
  int cells_;
  std::vector<Node> nodes_;
  std::priority_queue<Entry> open_;
  StateSet closed_;
};

}  // namespace mapfw::lns
