#pragma once
// Space-time occupancy of agent paths, for replanning a few agents around all
// the others (the LNS refiner; its planners: sipp.hpp, layered_planner.hpp). A path
// ends at its agent's goal, where the agent then stays forever ("parked").
#include <bit>
#include <cstdint>
#include <utility>
#include <vector>

#include "mapfw/solvers/agent_distances.hpp"
#include "mapfw/solvers/deadline.hpp"
#include "mapfw/solvers/pibt.hpp"

namespace mapfw::solvers::lns {

using Path = std::vector<CellId>;  // path[t] for t = 0 .. arrival time

class Reservations {
 public:
  explicit Reservations(const Grid& grid)
      : cells_(grid.size()),
        cols_(grid.cols()),
        layer_words_(grid.size() <= kLayeredMaxCells && grid.cols() >= 2 ? (grid.size() + 63) / 64 : 0),
        visits_(grid.size(), 0),
        parked_since_(grid.size(), kNever),
        parked_agent_(grid.size(), -1),
        parked_layer_(layer_words_, 0),
        quiet_layer_(layer_words_, 0) {}
  void add(int agent, const Path& path);
  void remove(int agent, const Path& path);
  // The agent at v at time t (-1 if none).
  int agent_at(int t, CellId v) const {
    if (t < horizon_ && bit(t, v, kBusy)) return occ_[static_cast<size_t>(v) * horizon_ + t];
    return t >= parked_since_[v] ? parked_agent_[v] : -1;
  }
  bool occupied(int t, CellId v) const { return (t < horizon_ && bit(t, v, kBusy)) || t >= parked_since_[v]; }
  // Moving u -> v between t and t+1 causes no vertex and no swap conflict
  // (nobody at v at t+1, and nobody moving v -> u meanwhile).
  bool move_allowed(int t, CellId u, CellId v) const {
    if (occupied(t + 1, v)) return false;
    return u == v || t >= horizon_ || !bit(t, v, direction(v, u));
  }
  // Earliest time from which v is never used again (kNever if someone parks there).
  int free_forever_from(CellId v) const;
  // Calls f(agent) for every reservation of v (an agent once per time step it is there).
  template <class F>
  void for_each_visitor(CellId v, F&& f) const {
    if (visits_[v] > 0) {
      const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
      for (int w = 0; w < words_; ++w) {
        for (uint64_t bits = row[w]; bits != 0; bits &= bits - 1) {
          f(occ_[static_cast<size_t>(v) * horizon_ + w * 64 + std::countr_zero(bits)]);
        }
      }
    }
    if (parked_agent_[v] >= 0) f(parked_agent_[v]);
  }
  // Calls f(t, agent) for every reservation of v before the horizon, in time order
  // (the agent parked there from the end of its path on included once, at that time).
  template <class F>
  void for_each_visit(CellId v, F&& f) const {
    if (visits_[v] == 0) return;
    const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
    for (int w = 0; w < words_; ++w) {
      for (uint64_t bits = row[w]; bits != 0; bits &= bits - 1) {
        const int t = w * 64 + std::countr_zero(bits);
        f(t, occ_[static_cast<size_t>(v) * horizon_ + t]);
      }
    }
  }
  // The path (ending parked on its last cell) conflicts with nobody reserved here.
  bool fits(const Path& path) const;
  // Appends v's maximal free time ranges [first, last] (last = kNever: open-ended).
  void safe_intervals(CellId v, std::vector<std::pair<int, int>>& out) const;
  int horizon() const { return horizon_; }
  // The bit planes, in both layouts: kBusy = somebody is here; a direction
  // plane = the one here moves that way next: east (+1), west (-1), south
  // (+cols), north (-cols).
  static constexpr int kBusy = 0, kEast = 1, kWest = 2, kSouth = 3, kNorth = 4;
  // Small maps also keep a time-major copy for the layered planner
  // (layered_planner.hpp): per time step one bitset over the cells per plane,
  // parked agents included in kBusy.
  static constexpr int kLayeredMaxCells = 1024;
  bool layered() const { return layer_words_ > 0; }
  int layer_words() const { return layer_words_; }
  const uint64_t* layer(int t, int plane) const {
    if (t < horizon_) return layers_.data() + (static_cast<size_t>(t) * kPlanes + plane) * layer_words_;
    return plane == kBusy ? parked_layer_.data() : quiet_layer_.data();  // everyone has arrived
  }
  // Makes room for paths up to this length at once (instead of growing step by step).
  void reserve(int horizon) { grow(horizon); }
  static constexpr int kNever = 1 << 30;

 private:
  // Bit planes per cell, each words_ words over time (the direction planes
  // give a swap check without looking up who it is). A cell's busy row is one
  // cache line for horizons up to 512.
  static constexpr int kPlanes = 5;
  int direction(CellId from, CellId to) const {
    const int diff = to - from;
    return diff == 1 ? kEast : diff == -1 ? kWest : diff == cols_ ? kSouth : kNorth;
  }
  uint64_t& word(int t, CellId v, int plane) {
    return bits_[(static_cast<size_t>(v) * kPlanes + plane) * words_ + static_cast<size_t>(t >> 6)];
  }
  bool bit(int t, CellId v, int plane) const {
    return (bits_[(static_cast<size_t>(v) * kPlanes + plane) * words_ + static_cast<size_t>(t >> 6)] >> (t & 63)) & 1u;
  }
  void grow(int horizon);
  void set_layer_bit(int t, int plane, CellId v, bool on) {
    uint64_t& w = layers_[(static_cast<size_t>(t) * kPlanes + plane) * layer_words_ + static_cast<size_t>(v >> 6)];
    const uint64_t mask = uint64_t{1} << (v & 63);
    w = on ? (w | mask) : (w & ~mask);
  }
  int cells_, cols_;
  int layer_words_;  // 0: no time-major copy (big map)
  int horizon_ = 0;  // a multiple of 64
  int words_ = 0;    // horizon_ / 64
  // Cell-major: a cell's times are contiguous. bits_ holds the planes above,
  // so a cell's safe intervals are a scan of a few words and conflict checks
  // stay in cache; occ_ (horizon_ ints per cell, read only where the busy bit
  // is set) says which agent it is.
  std::vector<uint64_t> bits_;
  std::vector<int32_t> occ_;
  // Reserved times per cell: most cells of a big map are never visited, and
  // their safe interval is known without scanning their row.
  std::vector<int> visits_;
  std::vector<int> parked_since_, parked_agent_;
  // Time-major copy (small maps): horizon_ x kPlanes bitsets of layer_words_ words;
  // beyond the horizon every reserved agent is parked (parked_layer_) and nobody moves.
  std::vector<uint64_t> layers_;
  std::vector<uint64_t> parked_layer_, quiet_layer_;
};

}  // namespace mapfw::solvers::lns
