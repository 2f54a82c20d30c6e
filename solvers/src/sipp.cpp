#include "sipp.hpp"

#include <algorithm>

namespace mapfw::solvers::lns {

int SafeIntervalPlanner::intervals_of(CellId v, const Reservations& res) {
  if (stamp_[v] != generation_) {
    stamp_[v] = generation_;
    scratch_.clear();
    res.safe_intervals(v, scratch_);
    first_[v] = static_cast<int>(intervals_.size());
    count_[v] = static_cast<int>(scratch_.size());
    for (const auto& [first, last] : scratch_) intervals_.push_back({first, last, Reservations::kNever});
  }
  return first_[v];
}

Path SafeIntervalPlanner::plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res,
                               int max_arrival, long max_expansions, const Deadline* deadline) {
  constexpr int kNever = Reservations::kNever;
  last_expansions_ = 0;
  timed_out_ = false;
  const int earliest = res.free_forever_from(goal);
  if (earliest == kNever || res.agent_at(0, start) >= 0) return {};
  if (++generation_ == 0) {  // wrapped: forget every old stamp once
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  intervals_.clear();
  nodes_.clear();
  open_ = {};
  // Arrival can be no earlier than the last time somebody else passes the goal.
  auto bound = [&](int t, CellId v) { return std::max(t + dist.get(agent, v), earliest); };
  if (bound(0, start) > max_arrival) return {};
  const int start_interval = intervals_of(start, res);  // starts at 0: start is free at t = 0
  intervals_[start_interval].best = 0;
  nodes_.push_back({start, 0, -1});
  open_.push({bound(0, start), dist.get(agent, start), 0, 0, start_interval});
  long& expansions = last_expansions_;
  expansions = 0;
  while (!open_.empty()) {
    const Entry e = open_.top();
    open_.pop();
    if (e.t > intervals_[e.interval].best) continue;  // a better arrival in this interval came later
    const Node n = nodes_[e.node];
    const int last = intervals_[e.interval].last;  // may wait here until `last`
    if (n.v == goal && last == kNever) {
      // The open-ended interval of the goal starts at `earliest`: rest here forever.
      Path path(n.t + 1);
      for (int k = e.node; k >= 0; k = nodes_[k].parent) {
        const int from = nodes_[k].parent >= 0 ? nodes_[nodes_[k].parent].t + 1 : 0;
        for (int t = from; t <= nodes_[k].t; ++t) path[t] = t == nodes_[k].t ? nodes_[k].v : nodes_[nodes_[k].parent].v;
      }
      return path;
    }
    if (++expansions > max_expansions) return {};
    // Counted across calls: a round of many short calls reads the clock as
    // rarely as one long call (with --cpu-clock each read is a system call).
    if (deadline != nullptr && ++unchecked_ >= kDeadlineEvery) {
      unchecked_ = 0;
      if (deadline->expired()) {
        timed_out_ = true;
        return {};
      }
    }
    const int latest_arrival = last == kNever ? kNever : last + 1;
    for (const CellId* u = adj_.begin(n.v); u != adj_.end(n.v); ++u) {
      const int h = dist.get(agent, *u);
      if (h == kUnreachable) continue;
      const int first_j = intervals_of(*u, res);
      const auto end_j = intervals_.begin() + first_j + count_[*u];
      // Skip the intervals over before we could get there (busy cells have many).
      const int from_j = static_cast<int>(
          std::partition_point(intervals_.begin() + first_j, end_j, [&](const Interval& iv) { return iv.last <= n.t; }) -
          intervals_.begin());
      for (int j = from_j; j < first_j + count_[*u]; ++j) {
        const Interval iv = intervals_[j];
        if (iv.first > latest_arrival) break;  // later intervals start even later
        int arrival = std::max(n.t + 1, iv.first);
        const int arrival_limit = std::min(latest_arrival, iv.last);
        // Vertex conflicts are excluded by the interval; swap conflicts depend on the time.
        while (arrival <= arrival_limit && !res.move_allowed(arrival - 1, n.v, *u)) ++arrival;
        if (arrival > arrival_limit || arrival >= intervals_[j].best) continue;
        const int f = std::max(arrival + h, earliest);
        if (f > max_arrival) continue;
        intervals_[j].best = arrival;
        nodes_.push_back({*u, arrival, e.node});
        open_.push({f, h, arrival, static_cast<int>(nodes_.size()) - 1, j});
      }
    }
  }
  return {};
}

}  // namespace mapfw::solvers::lns
