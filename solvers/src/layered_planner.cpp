#include "layered_planner.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <stdexcept>

namespace mapfw::solvers::lns {

namespace {
constexpr int kMaxWords = (Reservations::kLayeredMaxCells + 63) / 64;

// Multi-word shifts of a bitset over cells: bit b moves to b + s (up) or b - s
// (down). W is a template argument so that the loops unroll.
template <int W>
void shift_up(const uint64_t* src, uint64_t* dst, int s) {
  const int q = s / 64, r = s % 64;
  for (int i = W - 1; i >= 0; --i) {
    const uint64_t hi = i - q >= 0 ? src[i - q] << r : 0;
    const uint64_t lo = r != 0 && i - q - 1 >= 0 ? src[i - q - 1] >> (64 - r) : 0;
    dst[i] = hi | lo;
  }
}
template <int W>
void shift_down(const uint64_t* src, uint64_t* dst, int s) {
  const int q = s / 64, r = s % 64;
  for (int i = 0; i < W; ++i) {
    const uint64_t lo = i + q < W ? src[i + q] >> r : 0;
    const uint64_t hi = r != 0 && i + q + 1 < W ? src[i + q + 1] << (64 - r) : 0;
    dst[i] = lo | hi;
  }
}

struct StepMasks {
  const uint64_t* free;
  const uint64_t* not_last_col;
  const uint64_t* not_first_col;
  int cols;
};

// next = the cells reachable at t + 1 from `cur` (the cells reachable at t):
// wait, or move one cell unless the one at the target moves back (a swap);
// nobody else at the cell at t + 1; within `near` when given. Returns the OR
// of next's words (0: nowhere to go).
template <int W>
uint64_t step_layer(const uint64_t* cur, uint64_t* next, const Reservations& res, int t, const StepMasks& m,
                    const uint64_t* near) {
  uint64_t a[W], b[W], acc[W];
  for (int i = 0; i < W; ++i) acc[i] = cur[i];
  shift_down<W>(res.layer(t, Reservations::kWest), a, 1);
  for (int i = 0; i < W; ++i) a[i] = cur[i] & m.not_last_col[i] & ~a[i];
  shift_up<W>(a, b, 1);
  for (int i = 0; i < W; ++i) acc[i] |= b[i];
  shift_up<W>(res.layer(t, Reservations::kEast), a, 1);
  for (int i = 0; i < W; ++i) a[i] = cur[i] & m.not_first_col[i] & ~a[i];
  shift_down<W>(a, b, 1);
  for (int i = 0; i < W; ++i) acc[i] |= b[i];
  shift_down<W>(res.layer(t, Reservations::kNorth), a, m.cols);
  for (int i = 0; i < W; ++i) a[i] = cur[i] & ~a[i];
  shift_up<W>(a, b, m.cols);
  for (int i = 0; i < W; ++i) acc[i] |= b[i];
  shift_up<W>(res.layer(t, Reservations::kSouth), a, m.cols);
  for (int i = 0; i < W; ++i) a[i] = cur[i] & ~a[i];
  shift_down<W>(a, b, m.cols);
  const uint64_t* busy = res.layer(t + 1, Reservations::kBusy);
  uint64_t any = 0;
  for (int i = 0; i < W; ++i) {
    uint64_t x = (acc[i] | b[i]) & m.free[i] & ~busy[i];
    if (near != nullptr) x &= near[i];
    next[i] = x;
    any |= x;
  }
  return any;
}

// step_layer for maps narrower than 64 columns (all of the training
// distribution, where it was half of dataset generation's CPU): the same
// bits, computed in one pass over the words. A move's source word j and its
// target word i differ by at most one, so the pass carries the source words it
// still needs in registers (e: east, w: west, s: south, n: north sources).
// The four-pass form above made the compiler keep a[] and b[] on the stack and
// read them back shifted by one word, a store-forwarding stall per word.
template <int W>
uint64_t step_layer_narrow(const uint64_t* cur, uint64_t* next, const Reservations& res, int t, const StepMasks& m,
                           const uint64_t* near) {
  const uint64_t* east = res.layer(t, Reservations::kEast);
  const uint64_t* west = res.layer(t, Reservations::kWest);
  const uint64_t* south = res.layer(t, Reservations::kSouth);
  const uint64_t* north = res.layer(t, Reservations::kNorth);
  const uint64_t* busy = res.layer(t + 1, Reservations::kBusy);
  const int s = m.cols, r = 64 - m.cols;  // 0 < s < 64
  const auto word = [](const uint64_t* bits, int j) { return j >= 0 && j < W ? bits[j] : uint64_t{0}; };
  // Agents in source word j that may move east / west / south / north: not
  // into the one coming the other way (a swap), and not off the map's side.
  const auto east_src = [&](int j) {
    return word(cur, j) & word(m.not_last_col, j) & ~((word(west, j) >> 1) | (word(west, j + 1) << 63));
  };
  const auto west_src = [&](int j) {
    return word(cur, j) & word(m.not_first_col, j) & ~((word(east, j) << 1) | (word(east, j - 1) >> 63));
  };
  const auto south_src = [&](int j) { return word(cur, j) & ~((word(north, j) >> s) | (word(north, j + 1) << r)); };
  const auto north_src = [&](int j) { return word(cur, j) & ~((word(south, j) << s) | (word(south, j - 1) >> r)); };
  uint64_t e_prev = 0, s_prev = 0;                // sources in word i - 1
  uint64_t w_here = west_src(0), n_here = north_src(0);  // sources in word i
  uint64_t any = 0;
#pragma GCC unroll 16
  for (int i = 0; i < W; ++i) {
    const uint64_t e_here = east_src(i), s_here = south_src(i);
    const uint64_t w_next = west_src(i + 1), n_next = north_src(i + 1);
    uint64_t x = cur[i];  // waiting
    x |= (e_here << 1) | (e_prev >> 63);
    x |= (w_here >> 1) | (w_next << 63);
    x |= (s_here << s) | (s_prev >> r);
    x |= (n_here >> s) | (n_next << r);
    x &= m.free[i] & ~busy[i];
    if (near != nullptr) x &= near[i];
    next[i] = x;
    any |= x;
    e_prev = e_here, s_prev = s_here, w_here = w_next, n_here = n_next;
  }
  return any;
}

using StepFn = uint64_t (*)(const uint64_t*, uint64_t*, const Reservations&, int, const StepMasks&, const uint64_t*);
template <int... Ws>
constexpr auto make_steps(std::integer_sequence<int, Ws...>) {
  return std::array<StepFn, sizeof...(Ws)>{{&step_layer<Ws + 1>...}};
}
template <int... Ws>
constexpr auto make_narrow_steps(std::integer_sequence<int, Ws...>) {
  return std::array<StepFn, sizeof...(Ws)>{{&step_layer_narrow<Ws + 1>...}};
}
constexpr auto kSteps = make_steps(std::make_integer_sequence<int, kMaxWords>{});  // kSteps[W - 1]
constexpr auto kNarrowSteps = make_narrow_steps(std::make_integer_sequence<int, kMaxWords>{});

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
    // Each cell at its own distance, then level k gets every level below it.
    masks.clear();
    for (CellId v = 0; v < cells_; ++v) {
      const int d = has(free_.data(), v) ? dist.get(agent, v) : kUnreachable;
      if (d == kUnreachable) continue;
      if (masks.size() < static_cast<size_t>(d + 1) * words_) masks.resize(static_cast<size_t>(d + 1) * words_, 0);
      masks[static_cast<size_t>(d) * words_ + (v >> 6)] |= uint64_t{1} << (v & 63);
    }
    const size_t levels_found = masks.size() / words_;
    for (size_t k = 1; k < levels_found; ++k) {
      for (int i = 0; i < words_; ++i) masks[k * words_ + i] |= masks[(k - 1) * words_ + i];
    }
    within_levels_[agent] = static_cast<int>(levels_found);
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
  const StepFn step = cols_ < 64 ? kNarrowSteps[W - 1] : kSteps[W - 1];
  const StepMasks step_masks{free_.data(), not_last_col_.data(), not_first_col_.data(), cols_};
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
    // Still able to reach the goal by max_arrival from there.
    const int left = max_arrival - (t + 1);
    const uint64_t* near = left < levels ? masks.data() + static_cast<size_t>(left) * W : nullptr;
    const uint64_t any = step(cur, next, res, t, step_masks, near);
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

}  // namespace mapfw::solvers::lns
