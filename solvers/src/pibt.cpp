#include "mapfw/solvers/pibt.hpp"

#include <algorithm>
#include <bit>

#include "mapfw/solvers/guidance.hpp"

namespace mapfw::solvers {

Adjacency::Adjacency(const Grid& grid)
    : neighbors_(static_cast<size_t>(grid.size()) * 4, kNoCell), degree_(grid.size(), 0) {
  std::array<CellId, 4> out;
  for (CellId v = 0; v < grid.size(); ++v) {
    if (!grid.is_free(v)) continue;
    const int n = grid.neighbors(v, out);
    degree_[v] = static_cast<uint8_t>(n);
    std::copy(out.begin(), out.begin() + n, neighbors_.begin() + static_cast<size_t>(v) * 4);
  }
}

PibtStep::PibtStep(const Grid& grid, const Adjacency& adjacency, const std::vector<CellId>& goals,
                   const AgentDistances& dist, uint64_t seed, bool swap)
    : grid_(grid),
      adj_(adjacency),
      goals_(goals),
      dist_(dist),
      rng_(seed),
      swap_(swap),
      occupied_now_(grid.size(), kNone),
      occupied_next_(grid.size(), kNone) {}

bool PibtStep::generate(const Config& from, Config& to, const std::vector<int>& order) {
  const int n = static_cast<int>(from.size());
  bool ok = true;
  for (int i = 0; i < n; ++i) {
    if (from[i] != kNoCell) occupied_now_[from[i]] = i;
  }
  // Constrained agents first: they must not collide among themselves.
  for (int i = 0; i < n && ok; ++i) {
    if (to[i] == kNoCell) continue;
    if (occupied_next_[to[i]] != kNone) { ok = false; break; }
    const int j = occupied_now_[to[i]];
    if (j != kNone && j != i && to[j] == from[i]) { ok = false; break; }
    occupied_next_[to[i]] = i;
  }
  // Each agent reads its own table around its cell: on big instances a cache
  // miss per agent, so the tables of agents a few places ahead are prefetched.
  constexpr int kAhead = 4;
  const bool reads_tables = action_scores_ == nullptr;
  for (int k = 0; k < n && ok; ++k) {
    if (reads_tables && k + kAhead < n) prefetch_tables(order[k + kAhead], from, to);
    const int i = order[k];
    if (from[i] != kNoCell && to[i] == kNoCell && !plan_agent(i, from, to)) ok = false;
  }
  // A failing agent deep in a recursion may be left where a constrained agent
  // wants to go; such a successor is rejected here rather than returned.
  if (ok) ok = conflict_free(from, to);
  for (int i = 0; i < n; ++i) {
    if (from[i] != kNoCell) occupied_now_[from[i]] = kNone;
    if (to[i] != kNoCell) occupied_next_[to[i]] = kNone;
  }
  return ok;
}

void PibtStep::prefetch_tables(int i, const Config& from, const Config& to) const {
  const CellId v = from[i];
  if (v == kNoCell || to[i] != kNoCell) return;
  dist_.prefetch(i, v);
  for (const CellId* u = adj_.begin(v); u != adj_.end(v); ++u) dist_.prefetch(i, *u);
}

bool PibtStep::conflict_free(const Config& from, const Config& to) {
  const int n = static_cast<int>(from.size());
  // Every reserved cell is some agent's entry in `to` (a reservation is only
  // ever overwritten together with `to`), so rebuilding from `to` is exact and
  // the caller's cleanup over `to` clears everything again.
  for (int i = 0; i < n; ++i) {
    if (to[i] != kNoCell) occupied_next_[to[i]] = kNone;
  }
  bool ok = true;
  for (int i = 0; i < n; ++i) {
    if (from[i] == kNoCell) continue;  // absent agent
    if (to[i] == kNoCell || occupied_next_[to[i]] != kNone) { ok = false; break; }
    occupied_next_[to[i]] = i;
  }
  if (ok) {
    for (int i = 0; i < n; ++i) {
      if (from[i] == kNoCell || to[i] == from[i]) continue;
      const int j = occupied_now_[to[i]];
      if (j != kNone && to[j] == from[i]) { ok = false; break; }
    }
  }
  return ok;
}

bool PibtStep::plan_agent(int i, const Config& from, Config& to) {
  const CellId v = from[i];
  std::array<CellId, 5> cand;
  // Four fixed-size copies (the adjacency pads with kNoCell) instead of a
  // degree-long copy, which compiled to a slow `rep movs`.
  const CellId* nb = adj_.begin(v);
  for (int k = 0; k < 4; ++k) cand[k] = nb[k];
  int k_count = adj_.degree(v);
  cand[k_count++] = v;
  if (action_scores_ == nullptr) {
    // Agents on my candidate cells may be planned next, by priority
    // inheritance: start loading their tables while mine are sorted.
    for (int k = 0; k + 1 < k_count; ++k) {
      const int j = occupied_now_[cand[k]];
      if (j != kNone) prefetch_tables(j, from, to);
    }
  }
  if (action_scores_ != nullptr) {
    // Preferred first; the sort is stable, so equal scores keep the adjacency order.
    const float* score = action_scores_ + static_cast<size_t>(i) * 5;
    std::array<float, 5> key;
    for (int k = 0; k < k_count; ++k) key[k] = -score[grid_.action_between(v, cand[k])];
    for (int a = 1; a < k_count; ++a) {
      for (int b = a; b > 0 && key[b] < key[b - 1]; --b) {
        std::swap(key[b], key[b - 1]);
        std::swap(cand[b], cand[b - 1]);
      }
    }
  } else {
    sort_by_distance(i, cand, k_count);
  }
  if (guidance_ != nullptr) {
    const CellId want = guidance_->next(i, v);
    for (int k = 1; k < k_count && want != kNoCell; ++k) {
      if (cand[k] == want) {
        std::rotate(cand.begin(), cand.begin() + k, cand.begin() + k + 1);
        break;
      }
    }
  }
  int swap_agent = kNone;
  if (swap_) {
    swap_agent = swap_partner(i, cand, from, to);
    // With a partner, back away first and drag it along (reference/lacam.md §4).
    if (swap_agent != kNone) std::reverse(cand.begin(), cand.begin() + k_count);
  }
  for (int k = 0; k < k_count; ++k) {
    const CellId u = cand[k];
    if (occupied_next_[u] != kNone) continue;
    const int j = occupied_now_[u];
    if (j != kNone && to[j] == v) continue;  // j is already moving into my cell
    occupied_next_[u] = i;
    to[i] = u;
    if (j != kNone && u != v && to[j] == kNoCell && !plan_agent(j, from, to)) continue;
    if (swap_agent != kNone && k == 0 && to[swap_agent] == kNoCell && occupied_next_[v] == kNone) {
      occupied_next_[v] = swap_agent;
      to[swap_agent] = v;
    }
    return true;
  }
  occupied_next_[v] = i;
  to[i] = v;
  return false;
}

void PibtStep::sort_by_distance(int i, std::array<CellId, 5>& cand, int count) {
  // Key: distance + a random tie-breaker, never negative, so its bit pattern
  // orders like the float. Each candidate becomes (key bits, position) and a
  // branchless 9-comparator network sorts the five: the order of a stable sort
  // by key, without the insertion sort's mispredicted branches. Absent slots
  // sort last. Random numbers are drawn in candidate order, as before.
  std::array<uint64_t, 5> packed;
  for (int k = 0; k < 5; ++k) {
    uint32_t bits = 0xFFFFFFFFu;
    if (k < count) {
      bits = std::bit_cast<uint32_t>(static_cast<float>(dist_.get(i, cand[k])) + static_cast<float>(rng_.uniform()));
    }
    packed[k] = (static_cast<uint64_t>(bits) << 3) | static_cast<uint64_t>(k);
  }
  const auto exchange = [&packed](int a, int b) {
    const uint64_t lo = std::min(packed[a], packed[b]), hi = std::max(packed[a], packed[b]);
    packed[a] = lo;
    packed[b] = hi;
  };
  exchange(0, 1), exchange(3, 4), exchange(2, 4), exchange(2, 3), exchange(0, 3);
  exchange(0, 2), exchange(1, 4), exchange(1, 3), exchange(1, 2);
  const std::array<CellId, 5> unsorted = cand;
  for (int k = 0; k < count; ++k) cand[k] = unsorted[packed[k] & 7];
}

int PibtStep::exits(CellId v, CellId from, CellId& exit) const {
  int n = 0;
  for (const CellId* u = adj_.begin(v); u != adj_.end(v); ++u) {
    if (*u == from) continue;
    const int a = occupied_now_[*u];
    if (adj_.degree(*u) == 1 && a != kNone && goals_[a] == *u) continue;
    exit = *u;
    ++n;
  }
  return n;
}

bool PibtStep::swap_required(int pusher, int puller, CellId v_pusher, CellId v_puller) const {
  // Push the puller along the corridor while it stands in the pusher's way.
  while (dist_.get(pusher, v_puller) < dist_.get(pusher, v_pusher)) {
    CellId next = kNoCell;
    const int n = exits(v_puller, v_pusher, next);
    if (n >= 2) return false;  // the puller can step aside
    if (n == 0) break;
    v_pusher = v_puller;
    v_puller = next;
  }
  return dist_.get(puller, v_pusher) < dist_.get(puller, v_puller) &&
         (dist_.get(pusher, v_pusher) == 0 || dist_.get(pusher, v_puller) < dist_.get(pusher, v_pusher));
}

bool PibtStep::swap_possible(CellId v_pusher, CellId v_puller) const {
  // Pull backwards until a branching cell gives room to pass.
  const CellId origin = v_pusher;
  while (v_puller != origin) {
    CellId next = kNoCell;
    const int n = exits(v_puller, v_pusher, next);
    if (n >= 2) return true;
    if (n == 0) return false;
    v_pusher = v_puller;
    v_puller = next;
  }
  return false;
}

int PibtStep::swap_partner(int i, const std::array<CellId, 5>& cand, const Config& from,
                           const Config& to) const {
  const CellId best = cand[0];
  const int j = occupied_now_[best];
  if (j != kNone && j != i && to[j] == kNoCell && swap_required(i, j, from[i], from[j]) &&
      swap_possible(from[j], from[i])) {
    return j;
  }
  // "Clear" (Push and Swap): a neighbour k that would have to push me back.
  if (best != from[i]) {
    for (const CellId* u = adj_.begin(from[i]); u != adj_.end(from[i]); ++u) {
      const int k = occupied_now_[*u];
      if (k != kNone && best != from[k] && swap_required(k, i, from[i], best) &&
          swap_possible(best, from[i])) {
        return k;
      }
    }
  }
  return kNone;
}

}  // namespace mapfw::solvers
