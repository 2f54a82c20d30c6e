#include "mapfw/solvers/guidance.hpp"

#include <algorithm>
#include <queue>

namespace mapfw::solvers {

namespace {
constexpr int kNoTime = 1 << 30;
}

Guidance::Guidance(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
                   uint64_t seed, int margin)
    : inst_(inst),
      dist_(dist),
      adj_(adjacency),
      rng_(seed),
      margin_(margin),
      cells_(grid.size()),
      n_(inst.size()),
      park_time_(grid.size(), kNoTime),
      closed_(grid.size(), 0),
      paths_(inst.size()),
      path_collisions_(inst.size(), 0),
      next_(inst.size()) {
  int longest = 0;
  for (int i = 0; i < n_; ++i) longest = std::max(longest, dist.get(i, inst.starts[i]));
  horizon_ = longest + margin_ + 1;
  count_.assign(static_cast<size_t>(horizon_) * cells_, 0);
}

void Guidance::add(const Path& p, int delta) {
  for (size_t t = 0; t < p.size(); ++t) count_[t * cells_ + p[t]] += delta;
}

long Guidance::plan(int agent, Path& out) {
  // A* over cells (each expanded once), time as g; lexicographic cost:
  // collisions with the other guide paths first, then length.
  struct Node {
    CellId v;
    int t;
    long c;
    int parent;
  };
  struct Entry {
    long c;
    int f, t, node;
    bool terminal;
    bool operator<(const Entry& o) const {
      if (c != o.c) return c > o.c;
      if (f != o.f) return f > o.f;
      return t < o.t;
    }
  };
  const CellId start = inst_.starts[agent], goal = inst_.goals[agent];
  const int limit = dist_.get(agent, start) + margin_;
  std::vector<Node> nodes{{start, 0, 0, -1}};
  std::priority_queue<Entry> open;
  if (++stamp_ == 0) {  // wrapped: clear the stamps once
    std::fill(closed_.begin(), closed_.end(), 0);
    stamp_ = 1;
  }
  auto closed = [&](CellId v) { return closed_[v] == stamp_; };
  open.push({0, dist_.get(agent, start), 0, 0, false});
  while (!open.empty()) {
    const Entry e = open.top();
    open.pop();
    const Node n = nodes[e.node];
    if (e.terminal) {
      out.assign(n.t + 1, kNoCell);
      for (int k = e.node; k >= 0; k = nodes[k].parent) out[nodes[k].t] = nodes[k].v;
      return e.c;
    }
    if (closed(n.v)) continue;
    closed_[n.v] = stamp_;
    if (n.v == goal) {
      // Resting on the goal collides with everyone who passes it later.
      long after = 0;
      for (int t = n.t + 1; t < horizon_; ++t) after += at(t, goal);
      open.push({n.c + after, n.t, n.t, e.node, true});
      continue;
    }
    for (const CellId* u = adj_.begin(n.v); u != adj_.end(n.v); ++u) {
      const int nt = n.t + 1;
      const int h = dist_.get(agent, *u);
      if (nt + h > limit || closed(*u)) continue;
      const long c = n.c + at(nt, *u) + (nt >= park_time_[*u] ? 1 : 0);
      nodes.push_back({*u, nt, c, e.node});
      open.push({c, nt + h, nt, static_cast<int>(nodes.size()) - 1, false});
    }
  }
  return -1;  // cannot happen: a shortest path is always within the limit
}

void Guidance::index(int agent) {
  auto& idx = next_[agent];
  idx.clear();
  const Path& p = paths_[agent];
  for (size_t t = 0; t + 1 < p.size(); ++t) idx.emplace_back(p[t], p[t + 1]);
  std::sort(idx.begin(), idx.end());
}

CellId Guidance::next(int agent, CellId v) const {
  const auto& idx = next_[agent];
  const auto it = std::lower_bound(idx.begin(), idx.end(), std::make_pair(v, CellId{-1}));
  return it != idx.end() && it->first == v ? it->second : kNoCell;
}

void Guidance::build(const Deadline& deadline, double until_ms, int max_passes) {
  std::vector<int> order(n_);
  for (int i = 0; i < n_; ++i) order[i] = i;
  long previous = -1;
  while (deadline.elapsed_ms() < until_ms && passes_ < max_passes) {
    rng_.shuffle(order);
    bool complete = true;
    for (int i : order) {
      if (deadline.elapsed_ms() >= until_ms) {
        complete = false;
        break;
      }
      if (!paths_[i].empty()) {
        add(paths_[i], -1);
        park_time_[inst_.goals[i]] = kNoTime;
      }
      Path p;
      const long c = plan(i, p);
      if (c < 0) continue;
      paths_[i] = std::move(p);
      path_collisions_[i] = c;
      add(paths_[i], +1);
      park_time_[inst_.goals[i]] = static_cast<int>(paths_[i].size()) - 1;
    }
    if (!complete) break;
    ++passes_;
    // Count on the final paths of this pass (the per-agent costs were taken
    // while later agents were still on their old paths).
    collisions_ = 0;
    for (int i = 0; i < n_; ++i) {
      const Path& p = paths_[i];
      for (size_t t = 1; t < p.size(); ++t) collisions_ += at(static_cast<int>(t), p[t]) - 1;
    }
    if (collisions_ == 0 || (passes_ >= 2 && previous >= 0 && collisions_ >= previous)) break;
    previous = collisions_;
  }
  for (int i = 0; i < n_; ++i) index(i);
}

}  // namespace mapfw::solvers
