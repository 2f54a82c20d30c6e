#include "layered_planner.hpp"

#include <algorithm>
#include <stdexcept>

namespace mapfw::lns {

namespace {
constexpr int kMaxWords = (Reservations::kLayeredMaxCells + 63) / 64;

// Multi-word shifts of a bitset over cells: bit b moves to b + s (up) or b - s (down).
void shift_up(const uint64_t* src, uint64_t* dst, int words, int s) {
  const int q = s / 64, r = s % 64;
  for (int i = words - 1; i >= 0; --i) {
    const uint64_t hi = i - q >= 0 ? src[i - q] << r : 0;
    const uint64_t lo = r != 0 && i - q - 1 >= 0 ? src[i - q - 1] >> (64 - r) : 0;
    dst[i] = hi | lo;
  }
}
void shift_down(const uint64_t* src, uint64_t* dst, int words, int s) {
  const int q = s / 64, r = s % 64;
  for (int i = 0; i < words; ++i) {
    const uint64_t lo = i + q < words ? src[i + q] >> r : 0;
    const uint64_t hi = r != 0 && i + q + 1 < words ? src[i + q + 1] << (64 - r) : 0;
    dst[i] = lo | hi;
  }
}
bool has(const uint64_t* bits, CellId v) { return (bits[v >> 6] >> (v & 63)) & 1u; }
}  // namespace

LayeredPlanner::LayeredPlanner(const Grid& grid)
    : cells_(grid.size()),
      cols_(grid.cols()),
      words_((grid.size() + 63) / 64),
      free_(words_, 0),
      not_last_col_(words_, 0),
      not_first_col_(words_, 0) {
  for (CellId v = 0; v < cells_; ++v) {
    const uint64_t bit = uint64_t{1} << (v & 63);
    if (grid.is_free(v)) free_[v >> 6] |= bit;
    if (v % cols_ != cols_ - 1) not_last_col_[v >> 6] |= bit;
    if (v % cols_ != 0) not_first_col_[v >> 6] |= bit;
  }
}

const std::vector<uint64_t>& LayeredPlanner::within(int agent, const AgentDistances& dist, int& levels) {
  if (agent >= static_cast<int>(within_.size())) {
    within_.resize(agent + 1);
    within_levels_.resize(agent + 1, -1);
  }
  std::vector<uint64_t>& masks = within_[agent];
  if (within_levels_[agent] < 0) {
    int far = 0;
    for (CellId v = 0; v < cells_; ++v) {
      const int d = has(free_.data(), v) ? dist.get(agent, v) : kUnreachable;
      if (d != kUnreachable) far = std::max(far, d);
    }
    masks.assign(static_cast<size_t>(far + 1) * words_, 0);
    for (CellId v = 0; v < cells_; ++v) {
      const int d = has(free_.data(), v) ? dist.get(agent, v) : kUnreachable;
      if (d == kUnreachable) continue;
      for (int k = d; k <= far; ++k) masks[static_cast<size_t>(k) * words_ + (v >> 6)] |= uint64_t{1} << (v & 63);
    }
    within_levels_[agent] = far + 1;
  }
  levels = within_levels_[agent];
  return masks;
}

Path LayeredPlanner::plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res,
                          int max_arrival, const Deadline* deadline) {
  constexpr int kNever = Reservations::kNever;
  last_steps_ = 0;
  timed_out_ = false;
  const int earliest = res.free_forever_from(goal);
  if (earliest == kNever || res.agent_at(0, start) >= 0) return {};
  const int d0 = dist.get(agent, start);
  if (d0 == kUnreachable || std::max(d0, earliest) > max_arrival) return {};
  // Past the horizon nothing moves: a goal still reachable is reached within `cells_` more steps.
  max_arrival = std::min(max_arrival, std::max(res.horizon(), earliest) + cells_);
  int levels = 0;
  const std::vector<uint64_t>& masks = within(agent, dist, levels);
  const int W = words_;
  // Each step writes its layer whole before it is read: only layer 0 needs clearing.
  if (reach_.size() < static_cast<size_t>(max_arrival + 1) * W) reach_.resize(static_cast<size_t>(max_arrival + 1) * W);
  std::fill(reach_.begin(), reach_.begin() + W, 0);
  reach_[start >> 6] |= uint64_t{1} << (start & 63);
  uint64_t a[kMaxWords], b[kMaxWords];
  int arrival = -1;
  for (int t = 0;; ++t) {
    const uint64_t* cur = reach_.data() + static_cast<size_t>(t) * W;
    if (t >= earliest && has(cur, goal)) {
      arrival = t;
      break;
    }
    if (t == max_arrival) break;
    ++last_steps_;
    if (deadline != nullptr && ++unchecked_ >= kDeadlineEvery) {
      unchecked_ = 0;
      if (deadline->expired()) {
        timed_out_ = true;
        return {};
      }
    }
    uint64_t* next = reach_.data() + static_cast<size_t>(t + 1) * W;
    std::copy(cur, cur + W, next);  // wait
    // A move from c in direction d is a swap if the one at c + d moves back to c.
    shift_down(res.layer(t, Reservations::kWest), a, W, 1);
    for (int i = 0; i < W; ++i) a[i] = cur[i] & not_last_col_[i] & ~a[i];
    shift_up(a, b, W, 1);
    for (int i = 0; i < W; ++i) next[i] |= b[i];
    shift_up(res.layer(t, Reservations::kEast), a, W, 1);
    for (int i = 0; i < W; ++i) a[i] = cur[i] & not_first_col_[i] & ~a[i];
    shift_down(a, b, W, 1);
    for (int i = 0; i < W; ++i) next[i] |= b[i];
    shift_down(res.layer(t, Reservations::kNorth), a, W, cols_);
    for (int i = 0; i < W; ++i) a[i] = cur[i] & ~a[i];
    shift_up(a, b, W, cols_);
    for (int i = 0; i < W; ++i) next[i] |= b[i];
    shift_up(res.layer(t, Reservations::kSouth), a, W, cols_);
    for (int i = 0; i < W; ++i) a[i] = cur[i] & ~a[i];
    shift_down(a, b, W, cols_);
    // Nobody else there at t + 1, and still able to reach the goal by max_arrival.
    const uint64_t* busy = res.layer(t + 1, Reservations::kBusyPlane);
    const int left = max_arrival - (t + 1);
    const uint64_t* near = left < levels ? masks.data() + static_cast<size_t>(left) * W : nullptr;
    uint64_t any = 0;
    for (int i = 0; i < W; ++i) {
      next[i] = (next[i] | b[i]) & free_[i] & ~busy[i];
      if (near != nullptr) next[i] &= near[i];
      any |= next[i];
    }
    if (any == 0) break;
  }
  if (arrival < 0) return {};
  // Walk back through the layers: each cell at t came from one at t - 1
  // (itself, by waiting, or a neighbour) by a move the reservations allow.
  Path path(arrival + 1);
  path[arrival] = goal;
  for (int t = arrival; t > 0; --t) {
    const CellId c = path[t];
    const uint64_t* before = reach_.data() + static_cast<size_t>(t - 1) * W;
    CellId from = kNoCell;
    if (has(before, c)) {
      from = c;
    } else {
      const int col = c % cols_;
      const CellId options[4] = {col + 1 < cols_ ? c + 1 : kNoCell, col > 0 ? c - 1 : kNoCell,
                                 c + cols_ < cells_ ? c + cols_ : kNoCell, c - cols_ >= 0 ? c - cols_ : kNoCell};
      for (const CellId p : options) {
        if (p != kNoCell && has(before, p) && res.move_allowed(t - 1, p, c)) {
          from = p;
          break;
        }
      }
    }
    if (from == kNoCell) throw std::logic_error("LayeredPlanner: a reached cell without a predecessor");
    path[t - 1] = from;
  }
  return path;
}

}  // namespace mapfw::lns
