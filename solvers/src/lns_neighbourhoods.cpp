// The refiner's neighbourhoods (which agents' paths a round removes), after
// MAPF-LNS (Li et al. IJCAI-21): random agents; the agents in the way of a
// much-delayed agent (random walks through space-time from its path); the
// agents that pass through the area around an intersection.
#include <algorithm>

#include "lns_refiner.hpp"

namespace mapfw::solvers::lns {

namespace {
constexpr int kDelayedSamples = 16;  // the most delayed of this many random agents
constexpr int kWalks = 8;            // random walks from the delayed agent's path
constexpr int kAreaCells = 64;       // cells looked at around an intersection
}  // namespace

bool Refiner::take(int agent, std::vector<int>& out) {
  if (agent < 0 || in_set_[agent]) return false;
  in_set_[agent] = 1;
  out.push_back(agent);
  return true;
}

void Refiner::pick_random(int k, std::vector<int>& out) {
  while (static_cast<int>(out.size()) < k) take(static_cast<int>(rng_.below(n_)), out);
}

void Refiner::pick_around_delayed(int k, std::vector<int>& out) {
  int worst = static_cast<int>(rng_.below(n_));
  for (int s = 1; s < kDelayedSamples; ++s) {
    const int a = static_cast<int>(rng_.below(n_));
    if (costs_[a] - lower_bounds_[a] > costs_[worst] - lower_bounds_[worst]) worst = a;
  }
  take(worst, out);
  // Walk from random points of its path, only through (cell, time) states
  // from which it could still arrive earlier than now; whoever occupies those
  // states is in the way of a shorter path.
  const Path& p = paths_[worst];
  const int arrival = static_cast<int>(p.size()) - 1;
  for (int walk = 0; walk < kWalks && static_cast<int>(out.size()) < k; ++walk) {
    int t = static_cast<int>(rng_.below(p.size()));
    CellId v = p[t];
    while (t < arrival && static_cast<int>(out.size()) < k) {
      CellId options[4];
      int count = 0;
      for (const CellId* u = adj_.begin(v); u != adj_.end(v); ++u) {
        const int d = dist_.get(worst, *u);
        if (d != kUnreachable && t + 1 + d < arrival) options[count++] = *u;
      }
      if (count == 0) break;
      v = options[rng_.below(count)];
      ++t;
      take(res_.agent_at(t, v), out);
    }
  }
}

void Refiner::pick_at_intersection(int k, std::vector<int>& out) {
  if (intersections_.empty()) return;
  if (++bfs_stamp_ == 0) {
    std::fill(bfs_seen_.begin(), bfs_seen_.end(), 0);
    bfs_stamp_ = 1;
  }
  // Breadth-first from a random intersection: the agents passing its area
  // (in random order per cell: a busy cell has many).
  bfs_queue_.clear();
  const CellId start = intersections_[rng_.below(intersections_.size())];
  bfs_queue_.push_back(start);
  bfs_seen_[start] = bfs_stamp_;
  std::vector<int> visitors;
  for (size_t head = 0; head < bfs_queue_.size() && head < kAreaCells && static_cast<int>(out.size()) < k; ++head) {
    const CellId v = bfs_queue_[head];
    visitors.clear();
    res_.for_each_visitor(v, [&](int a) { visitors.push_back(a); });
    rng_.shuffle(visitors);
    for (size_t i = 0; i < visitors.size() && static_cast<int>(out.size()) < k; ++i) take(visitors[i], out);
    for (const CellId* u = adj_.begin(v); u != adj_.end(v); ++u) {
      if (bfs_seen_[*u] != bfs_stamp_) {
        bfs_seen_[*u] = bfs_stamp_;
        bfs_queue_.push_back(*u);
      }
    }
  }
}

}  // namespace mapfw::solvers::lns
