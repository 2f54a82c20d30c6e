#include "reservations.hpp"

#include <algorithm>

namespace mapfw::lns {

void Reservations::grow(int horizon) {
  if (horizon <= horizon_) return;
  const int target = std::max(horizon, horizon_ + horizon_ / 4 + 8);
  occ_.resize(static_cast<size_t>(target) * cells_, -1);
  horizon_ = target;
}

void Reservations::add(int agent, const Path& path) {
  grow(static_cast<int>(path.size()));
  for (size_t t = 0; t < path.size(); ++t) occ_[t * cells_ + path[t]] = agent;
  parked_since_[path.back()] = static_cast<int>(path.size()) - 1;
  parked_agent_[path.back()] = agent;
}

void Reservations::remove(int agent, const Path& path) {
  for (size_t t = 0; t < path.size(); ++t) {
    int32_t& slot = occ_[t * cells_ + path[t]];
    if (slot == agent) slot = -1;
  }
  if (parked_agent_[path.back()] == agent) {
    parked_since_[path.back()] = kNever;
    parked_agent_[path.back()] = -1;
  }
}

int Reservations::free_forever_from(CellId v) const {
  if (parked_agent_[v] >= 0) return kNever;
  for (int t = horizon_ - 1; t >= 0; --t) {
    if (occ_[static_cast<size_t>(t) * cells_ + v] >= 0) return t + 1;
  }
  return 0;
}

Path SpaceTimeAstar::plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res,
                          int max_arrival, long max_expansions) {
  const int earliest = res.free_forever_from(goal);
  if (earliest == Reservations::kNever) return {};
  nodes_.clear();
  closed_.clear();
  open_ = {};
  auto key = [&](int t, CellId v) { return static_cast<uint64_t>(t) * static_cast<uint64_t>(cells_) + v; };
  auto bound = [&](int t, CellId v) { return std::max(t + dist.get(agent, v), earliest); };
  if (bound(0, start) > max_arrival || res.agent_at(0, start) >= 0) return {};
  nodes_.push_back({start, 0, -1});
  open_.push({bound(0, start), 0, 0});
  long expansions = 0;
  while (!open_.empty()) {
    const Entry e = open_.top();
    open_.pop();
    const Node n = nodes_[e.node];
    if (!closed_.insert(key(n.t, n.v))) continue;
    if (n.v == goal && n.t >= earliest) {
      Path path(n.t + 1);
      for (int k = e.node; k >= 0; k = nodes_[k].parent) path[nodes_[k].t] = nodes_[k].v;
      return path;
    }
    if (++expansions > max_expansions) return {};
    const int nt = n.t + 1;
    auto consider = [&](CellId u) {
      if (dist.get(agent, u) == kUnreachable) return;
      const int f = bound(nt, u);
      if (f > max_arrival || !res.move_allowed(n.t, n.v, u) || closed_.contains(key(nt, u))) return;
      nodes_.push_back({u, nt, e.node});
      open_.push({f, nt, static_cast<int>(nodes_.size()) - 1});
    };
    for (const CellId* u = adj_.begin(n.v); u != adj_.end(n.v); ++u) consider(*u);
    // Past the last reservation nothing changes any more, so waiting only helps
    // while the goal is still in use.
    if (n.t < res.horizon() || n.t < earliest) consider(n.v);
  }
  return {};
}

}  // namespace mapfw::lns
