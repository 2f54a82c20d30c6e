// Observation encoder; see encoder.hpp and docs/tokens.md for the format.
#include "mapfw/tokens/encoder.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace mapfw::tokens {
namespace {

// Per-thread scratch of the neighbour BFS: a visit stamp per cell (so nothing
// is cleared between searches) and the frontier.
struct BfsScratch {
  std::vector<uint32_t> stamp;
  uint32_t current = 0;
  std::vector<CellId> queue;
  std::vector<std::pair<int, int>> found;  // (BFS distance, agent)

  void begin(size_t cells) {
    if (stamp.size() < cells) stamp.assign(cells, 0), current = 0;
    if (++current == 0) std::fill(stamp.begin(), stamp.end(), 0), current = 1;
  }
};
thread_local BfsScratch scratch;

Token cost_token(int d, int d0) {
  if (d == kUnreachable || d0 == kUnreachable) return kTokBlocked;
  const int v = d - d0;
  if (v > kValueLimit) return kTokAbove;
  if (v < -kValueLimit) return kTokBelow;
  return value_token(v);
}

void check_cells(const Grid& grid, std::span<const CellId> cells, const char* what) {
  for (size_t i = 0; i < cells.size(); ++i)
    if (!grid.is_free(cells[i]))
      throw std::invalid_argument(std::string("observation encoder: ") + what + " of agent " + std::to_string(i) +
                                  " is not a free cell of the map");
}

}  // namespace

ObservationEncoder::ObservationEncoder(std::shared_ptr<DistanceCache> cache) : cache_(std::move(cache)) {
  if (!cache_) throw std::invalid_argument("observation encoder: no distance cache");
  cache_->grid().components();  // computed once here, read concurrently later
}

ObservationEncoder::ObservationEncoder(const Grid& grid) : ObservationEncoder(std::make_shared<DistanceCache>(grid)) {}

void ObservationEncoder::reset(std::span<const CellId> positions, std::span<const CellId> goals) {
  const Grid& g = grid();
  if (positions.size() != goals.size())
    throw std::invalid_argument("observation encoder: " + std::to_string(positions.size()) + " positions but " +
                                std::to_string(goals.size()) + " goals");
  check_cells(g, positions, "position");
  check_cells(g, goals, "goal");
  const size_t n = positions.size();
  positions_.assign(positions.begin(), positions.end());
  goals_.assign(goals.begin(), goals.end());
  tables_.resize(n);
  for (size_t i = 0; i < n; ++i) tables_[i] = &cache_->table(goals_[i]);
  history_.assign(n, {kTokNoAction, kTokNoAction, kTokNoAction, kTokNoAction, kTokNoAction});
  active_.assign(n, 1);
  greedy_.resize(n);
  t_ = 0;
  place_agents();
}

void ObservationEncoder::reset(const Simulator& sim) { reset(sim.positions(), sim.goals()); }

void ObservationEncoder::step(std::span<const CellId> positions, std::span<const Action> executed,
                              std::span<const uint8_t> active) {
  const size_t n = positions_.size();
  if (positions.size() != n || executed.size() != n || (!active.empty() && active.size() != n))
    throw std::invalid_argument("observation encoder: step needs one position and one action per agent (" +
                                std::to_string(n) + ")");
  for (size_t i = 0; i < n; ++i) {
    if (executed[i] >= kNumActions)
      throw std::invalid_argument("observation encoder: action " + std::to_string(executed[i]) + " of agent " +
                                  std::to_string(i) + " is not in 0..4");
    auto& h = history_[i];
    std::copy(h.begin() + 1, h.end(), h.begin());
    h.back() = action_token(executed[i]);
  }
  positions_.assign(positions.begin(), positions.end());
  if (!active.empty()) active_.assign(active.begin(), active.end());
  ++t_;
  place_agents();
}

void ObservationEncoder::step(const Simulator& sim) {
  std::vector<uint8_t> active(sim.num_agents());
  for (int i = 0; i < sim.num_agents(); ++i) active[i] = sim.active(i) ? 1 : 0;
  step(sim.positions(), sim.executed(), active);
}

// Rebuilds occupancy and the greedy bits of every agent for the current step.
void ObservationEncoder::place_agents() {
  const Grid& g = grid();
  if (occupant_.size() != static_cast<size_t>(g.size())) occupant_.assign(g.size(), -1);
  else std::fill(occupant_.begin(), occupant_.end(), -1);
  for (int i = 0; i < num_agents(); ++i) {
    if (!active_[i]) continue;
    if (occupant_[positions_[i]] != -1)
      throw std::invalid_argument("observation encoder: agents " + std::to_string(occupant_[positions_[i]]) +
                                  " and " + std::to_string(i) + " share a cell at step " + std::to_string(t_));
    occupant_[positions_[i]] = i;
  }
  for (int i = 0; i < num_agents(); ++i) greedy_[i] = greedy_of(i);
}

// A move's bit is set when its cell is free and strictly closer to the agent's goal.
Token ObservationEncoder::greedy_of(int agent) const {
  const Grid& g = grid();
  const DistanceTable& table = *tables_[agent];
  const CellId v = positions_[agent];
  const int here = table.get(v);
  bool bit[5] = {false, false, false, false, false};
  for (Action a = kUp; a <= kRight; ++a) {
    const CellId u = g.move(v, a);
    bit[a] = u != kNoCell && table.get(u) < here;
  }
  return greedy_token(bit[kUp], bit[kDown], bit[kLeft], bit[kRight]);
}

void ObservationEncoder::encode(int agent, std::span<uint8_t> out, std::span<int> slots) const {
  if (agent < 0 || agent >= num_agents())
    throw std::invalid_argument("observation encoder: no agent " + std::to_string(agent));
  if (out.size() != static_cast<size_t>(kSeqLen) || (!slots.empty() && slots.size() != static_cast<size_t>(kMaxAgents)))
    throw std::invalid_argument("observation encoder: out needs 256 tokens and slots 13 entries");
  const Grid& g = grid();
  const CellId self = positions_[agent];
  const Cell c0 = g.cell(self);

  // 11x11 cost-to-go window relative to the centre; off-map cells are the padding obstacles.
  const DistanceTable& table = *tables_[agent];
  const int d0 = table.get(self);
  for (int dr = -kWindowRadius; dr <= kWindowRadius; ++dr)
    for (int dc = -kWindowRadius; dc <= kWindowRadius; ++dc) {
      const int r = c0.row + dr, c = c0.col + dc;
      out[window_pos(dr, dc)] = g.is_free(r, c) ? cost_token(table.get(g.id(r, c)), d0) : kTokBlocked;
    }

  // Neighbours: reachable agents within Chebyshev 5, by BFS distance from the
  // observer, then index; the observer first (distance 0).
  const auto& comp = g.components();
  int candidates = 0;
  for (int dr = -kNeighbourRadius; dr <= kNeighbourRadius; ++dr)
    for (int dc = -kNeighbourRadius; dc <= kNeighbourRadius; ++dc) {
      const int r = c0.row + dr, c = c0.col + dc;
      if (!g.in_bounds(r, c)) continue;
      const CellId v = g.id(r, c);
      const int o = occupant_[v];
      if (o >= 0 && o != agent && comp[v] == comp[self]) ++candidates;
    }
  BfsScratch& s = scratch;
  s.found.clear();
  s.found.emplace_back(0, agent);
  if (candidates > 0) {
    // Level-by-level BFS over the static map, stopped once every candidate is
    // found, or 13 agents are and their distance level is complete.
    s.begin(static_cast<size_t>(g.size()));
    s.queue.clear();
    s.queue.push_back(self);
    s.stamp[self] = s.current;
    size_t head = 0;
    int found_others = 0;
    for (int dist = 0; head < s.queue.size(); ++dist) {
      const size_t level_end = s.queue.size();
      for (; head < level_end; ++head) {
        const CellId v = s.queue[head];
        const int o = occupant_[v];
        if (dist > 0 && o >= 0) {
          const Cell cv = g.cell(v);
          if (std::abs(cv.row - c0.row) <= kNeighbourRadius && std::abs(cv.col - c0.col) <= kNeighbourRadius) {
            s.found.emplace_back(dist, o);
            ++found_others;
          }
        }
        for (Action a = kUp; a <= kRight; ++a) {
          const CellId u = g.move(v, a);
          if (u != kNoCell && s.stamp[u] != s.current) {
            s.stamp[u] = s.current;
            s.queue.push_back(u);
          }
        }
      }
      if (found_others == candidates || static_cast<int>(s.found.size()) >= kMaxAgents) break;
    }
    std::sort(s.found.begin() + 1, s.found.end());
  }

  const int shown = std::min(static_cast<int>(s.found.size()), kMaxAgents);
  for (int k = 0; k < kMaxAgents; ++k) {
    uint8_t* block = out.data() + block_pos(k, 0);
    if (k >= shown) {
      std::fill(block, block + kBlockSize, kTokPad);
      if (!slots.empty()) slots[k] = -1;
      continue;
    }
    const int j = s.found[k].second;
    const Cell pj = g.cell(positions_[j]), gj = g.cell(goals_[j]);
    block[kOffRelRow] = value_token(pj.row - c0.row);
    block[kOffRelCol] = value_token(pj.col - c0.col);
    block[kOffGoalRow] = value_token(clamp_value(gj.row - c0.row));
    block[kOffGoalCol] = value_token(clamp_value(gj.col - c0.col));
    std::copy(history_[j].begin(), history_[j].end(), block + kOffHistory);
    block[kOffGreedy] = greedy_[j];
    if (!slots.empty()) slots[k] = j;
  }
  std::fill(out.begin() + kPadsBegin, out.end(), kTokPad);
}

void ObservationEncoder::encode_all(std::span<uint8_t> out, std::span<int> slots, int threads) const {
  const size_t n = positions_.size();
  if (out.size() != n * kSeqLen || (!slots.empty() && slots.size() != n * kMaxAgents))
    throw std::invalid_argument("observation encoder: encode_all needs n*256 tokens and n*13 slots");
  auto run = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      encode(static_cast<int>(i), out.subspan(i * kSeqLen, kSeqLen),
             slots.empty() ? std::span<int>() : slots.subspan(i * kMaxAgents, kMaxAgents));
  };
  const size_t workers = std::min(n, static_cast<size_t>(std::max(threads, 1)));
  if (workers <= 1) return run(0, n);
  std::vector<std::thread> pool;
  for (size_t w = 0; w < workers; ++w) pool.emplace_back(run, n * w / workers, n * (w + 1) / workers);
  for (auto& th : pool) th.join();
}

}  // namespace mapfw::tokens
