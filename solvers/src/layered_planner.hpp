#pragma once
// The LNS refiner's single-agent planner for small maps (the paper's training
// distribution, 17-21 cells a side): breadth-first over time, with the set of
// cells the agent can be in at time t held as one bitset over the map. A step
// is a few shifts and masks of those words (wait, and one shift per
// direction, minus the moves that would swap with somebody), instead of SIPP's
// per-state expansions. It answers the same question as SafeIntervalPlanner
// (reservations.hpp): the earliest arrival after which the agent can rest on
// its goal for good, within max_arrival, avoiding vertex and swap conflicts
// with everybody reserved; it reads Reservations' time-major copy.
#include <cstdint>
#include <vector>

#include "reservations.hpp"

namespace mapfw::solvers::lns {

class LayeredPlanner {
 public:
  explicit LayeredPlanner(const Grid& grid);
  // For maps whose Reservations keep the time-major copy (Reservations::layered()).
  Path plan(int agent, CellId start, CellId goal, const AgentDistances& dist, const Reservations& res, int max_arrival,
            const Deadline* deadline = nullptr);
  long last_steps() const { return last_steps_; }  // time steps computed by the last call
  bool timed_out() const { return timed_out_; }
  static constexpr long kDeadlineEvery = 512;  // steps, counted over all calls

 private:
  // Cells with dist(agent, cell) <= k, for k = 0 .. the agent's largest finite distance.
  const std::vector<uint64_t>& within(int agent, const AgentDistances& dist, int& levels);

  int cells_, cols_, words_;
  std::vector<uint64_t> free_;                     // the map's free cells
  std::vector<uint64_t> not_last_col_, not_first_col_;  // cells that can move east / west
  std::vector<std::vector<uint64_t>> within_;      // per agent, built on first use
  std::vector<int> within_levels_;
  std::vector<uint64_t> reach_;                    // reach_[t * words_ ..]: where the agent can be at t
  long last_steps_ = 0;
  long unchecked_ = 0;
  bool timed_out_ = false;
};

}  // namespace mapfw::solvers::lns
