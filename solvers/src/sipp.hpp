#pragma once
// The LNS refiner's single-agent planner on large maps: SIPP over the
// reservations of everybody else (reservations.hpp).
#include <queue>
#include <utility>
#include <vector>

#include "mapfw/solvers/agent_distances.hpp"
#include "mapfw/solvers/deadline.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "reservations.hpp"

namespace mapfw::solvers::lns {

// SIPP (Phillips & Likhachev 2011): A* over (cell, safe interval) with the
// earliest arrival in each interval, which dominates later arrivals because the
// agent may wait inside the interval. Minimises the arrival time after which
// the agent rests on its goal; swap conflicts are checked per departure time.
// Returns an empty path if none arrives by max_arrival within the expansion budget,
// or if the deadline (when given) passes: it is read every kDeadlineEvery expansions,
// counted over all calls, so a call overruns it by at most that many (a fraction
// of a millisecond) and a caller need not read the clock between calls.
class SafeIntervalPlanner {
 public:
  explicit SafeIntervalPlanner(const Adjacency& adjacency, int cells)
      : adj_(adjacency), stamp_(cells, 0), first_(cells, 0), count_(cells, 0) {}
  Path plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res, int max_arrival,
            long max_expansions, const Deadline* deadline = nullptr);
  long last_expansions() const { return last_expansions_; }
  // The last plan() call stopped because the deadline had passed.
  bool timed_out() const { return timed_out_; }
  static constexpr long kDeadlineEvery = 512;

 private:
  struct Interval {
    int first, last;  // inclusive; last = kNever for the open-ended one
    int best;         // earliest arrival found so far (kNever: none)
  };
  struct Node {
    CellId v;
    int t;
    int parent;
  };
  struct Entry {
    int f, h, t, node, interval;
    // Min f, then nearest to the goal, then latest. The bound is often the time
    // the goal becomes free for good, equal for a whole region: without the h
    // tie-break the search would sweep that region before heading to the goal.
    bool operator<(const Entry& o) const {
      if (f != o.f) return f > o.f;
      if (h != o.h) return h > o.h;
      return t < o.t;
    }
  };
  // Index of v's first interval in intervals_ (computed once per plan call).
  int intervals_of(CellId v, const Reservations& res);

  const Adjacency& adj_;
  std::vector<uint32_t> stamp_;  // per cell: plan call that computed its intervals
  std::vector<int> first_, count_;
  uint32_t generation_ = 0;
  long last_expansions_ = 0;
  long unchecked_ = 0;  // expansions since the deadline was last read
  bool timed_out_ = false;
  std::vector<Interval> intervals_;
  std::vector<std::pair<int, int>> scratch_;
  std::vector<Node> nodes_;
  std::priority_queue<Entry> open_;
};

}  // namespace mapfw::solvers::lns
