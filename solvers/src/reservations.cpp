#include "reservations.hpp"

#include <algorithm>
#include <bit>

namespace mapfw::lns {

void Reservations::grow(int horizon) {
  if (horizon <= horizon_) return;
  const int target = (std::max(horizon, horizon_ + horizon_ / 4 + 8) + 63) & ~63;
  const int words = target / 64;
  std::vector<int32_t> wider(static_cast<size_t>(target) * cells_, -1);
  std::vector<uint64_t> wider_bits(static_cast<size_t>(words) * cells_ * kPlanes, 0);
  for (size_t v = 0; v < static_cast<size_t>(cells_); ++v) {
    std::copy_n(occ_.begin() + static_cast<std::ptrdiff_t>(v * horizon_), horizon_,
                wider.begin() + static_cast<std::ptrdiff_t>(v * target));
    for (size_t plane = 0; plane < kPlanes; ++plane) {
      std::copy_n(bits_.begin() + static_cast<std::ptrdiff_t>((v * kPlanes + plane) * words_), words_,
                  wider_bits.begin() + static_cast<std::ptrdiff_t>((v * kPlanes + plane) * words));
    }
  }
  occ_.swap(wider);
  bits_.swap(wider_bits);
  if (layered()) {
    // The new steps are past every reserved path's end: all those agents are parked.
    layers_.resize(static_cast<size_t>(target) * kPlanes * layer_words_, 0);
    for (int t = horizon_; t < target; ++t) {
      std::copy(parked_layer_.begin(), parked_layer_.end(),
                layers_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(t) * kPlanes * layer_words_));
    }
  }
  horizon_ = target;
  words_ = words;
}

void Reservations::add(int agent, const Path& path) {
  grow(static_cast<int>(path.size()));
  for (size_t t = 0; t < path.size(); ++t) {
    const CellId v = path[t];
    const int ti = static_cast<int>(t);
    const uint64_t mask = uint64_t{1} << (t & 63);
    uint64_t& busy = word(ti, v, kBusy);
    visits_[v] += (busy & mask) == 0;
    busy |= mask;
    const bool moves = t + 1 < path.size() && path[t + 1] != v;
    const int plane = moves ? direction(v, path[t + 1]) : kBusy;
    if (moves) word(ti, v, plane) |= mask;
    occ_[static_cast<size_t>(v) * horizon_ + t] = agent;
    if (layered()) {
      set_layer_bit(ti, kBusy, v, true);
      if (moves) set_layer_bit(ti, plane, v, true);
    }
  }
  parked_since_[path.back()] = static_cast<int>(path.size()) - 1;
  parked_agent_[path.back()] = agent;
  if (layered()) {
    for (int t = static_cast<int>(path.size()); t < horizon_; ++t) set_layer_bit(t, kBusy, path.back(), true);
    parked_layer_[static_cast<size_t>(path.back() >> 6)] |= uint64_t{1} << (path.back() & 63);
  }
}

void Reservations::remove(int agent, const Path& path) {
  for (size_t t = 0; t < path.size(); ++t) {
    const CellId v = path[t];
    const int ti = static_cast<int>(t);
    const uint64_t mask = uint64_t{1} << (t & 63);
    int32_t& slot = occ_[static_cast<size_t>(v) * horizon_ + t];
    uint64_t& busy = word(ti, v, kBusy);
    if ((busy & mask) && slot == agent) {
      busy &= ~mask;
      for (int plane = 1; plane < kPlanes; ++plane) word(ti, v, plane) &= ~mask;
      slot = -1;
      --visits_[v];
      if (layered()) {
        set_layer_bit(ti, kBusy, v, false);
        if (t + 1 < path.size() && path[t + 1] != v) set_layer_bit(ti, direction(v, path[t + 1]), v, false);
      }
    }
  }
  if (parked_agent_[path.back()] == agent) {
    parked_since_[path.back()] = kNever;
    parked_agent_[path.back()] = -1;
    if (layered()) {
      for (int t = static_cast<int>(path.size()); t < horizon_; ++t) set_layer_bit(t, kBusy, path.back(), false);
      parked_layer_[static_cast<size_t>(path.back() >> 6)] &= ~(uint64_t{1} << (path.back() & 63));
    }
  }
}

int Reservations::free_forever_from(CellId v) const {
  if (parked_agent_[v] >= 0) return kNever;
  if (visits_[v] == 0) return 0;
  const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
  for (int w = words_ - 1; w >= 0; --w) {
    const uint64_t busy = row[w];
    if (busy != 0) return w * 64 + (63 - std::countl_zero(busy)) + 1;
  }
  return 0;
}

bool Reservations::fits(const Path& path) const {
  if (agent_at(0, path[0]) >= 0) return false;
  for (size_t t = 0; t + 1 < path.size(); ++t) {
    if (!move_allowed(static_cast<int>(t), path[t], path[t + 1])) return false;
  }
  return free_forever_from(path.back()) <= static_cast<int>(path.size()) - 1;
}

void Reservations::safe_intervals(CellId v, std::vector<std::pair<int, int>>& out) const {
  const int parked = parked_agent_[v] >= 0 ? parked_since_[v] : kNever;
  int first = 0;
  if (visits_[v] > 0) {
    const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
    for (int w = 0; w < words_; ++w) {
      for (uint64_t bits = row[w]; bits != 0; bits &= bits - 1) {
        const int t = w * 64 + std::countr_zero(bits);
        if (t >= parked) break;
        if (first < t) out.emplace_back(first, t - 1);
        first = t + 1;
      }
    }
  }
  if (parked == kNever) {
    out.emplace_back(first, kNever);
  } else if (first < parked) {
    out.emplace_back(first, parked - 1);
  }
}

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

}  // namespace mapfw::lns
