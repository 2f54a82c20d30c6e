#pragma once
// The MAPF-GPT observation encoder (SPEC §4, docs/tokens.md). It keeps the state
// of one episode (positions, executed-move histories, greedy bits, occupancy)
// and encodes the 256-token observation of any agent, or of all agents of a
// step in one call. Cost-to-go comes from the lazy per-goal DistanceTables of
// the core DistanceCache it is given, so nothing is computed all-pairs and
// tables are shared between agents, and with whoever else holds the cache (the
// episode's solver, a shield, other episodes on the same map).
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/grid.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::tokens {

class ObservationEncoder {
 public:
  explicit ObservationEncoder(std::shared_ptr<DistanceCache> cache);
  // With a cache of its own.
  explicit ObservationEncoder(const Grid& grid);

  // Starts an episode at t = 0: every history is `n n n n n`.
  // Throws std::invalid_argument on mismatched sizes, cells that are not free
  // or two agents on one cell.
  void reset(std::span<const CellId> positions, std::span<const CellId> goals);
  void reset(const Simulator& sim);
  // Advances one step: the positions after it and the actions actually
  // executed (wait where the simulator reverted a move). `active` (optional,
  // one entry per agent) hides agents that left the map in "finish" mode.
  void step(std::span<const CellId> positions, std::span<const Action> executed,
            std::span<const uint8_t> active = {});
  // Reads positions, executed actions and activity from the simulator.
  void step(const Simulator& sim);

  int num_agents() const { return static_cast<int>(positions_.size()); }
  int t() const { return t_; }
  const Grid& grid() const { return cache_->grid(); }
  const std::vector<CellId>& positions() const { return positions_; }
  const std::vector<CellId>& goals() const { return goals_; }

  // The observation of `agent` into `out` (256 tokens). `slots`, if given
  // (13 entries), receives the agent index shown in each block, -1 for empty.
  // Thread-safe between concurrent calls (scratch memory is per thread).
  void encode(int agent, std::span<uint8_t> out, std::span<int> slots = {}) const;
  // Every agent's observation: out = n*256 tokens in agent order, slots
  // (optional) n*13. `threads` > 1 splits the agents over that many threads.
  void encode_all(std::span<uint8_t> out, std::span<int> slots = {}, int threads = 1) const;

 private:
  Token greedy_of(int agent) const;
  void place_agents();

  std::shared_ptr<DistanceCache> cache_;
  std::vector<CellId> positions_, goals_;
  std::vector<const DistanceTable*> tables_;            // per agent: table of its goal
  std::vector<std::array<Token, kHistoryLen>> history_;  // oldest first
  std::vector<Token> greedy_;                            // greedy-bits token per agent, this step
  std::vector<uint8_t> active_;
  std::vector<int32_t> occupant_;                        // cell -> agent, -1 if none
  int t_ = 0;
};

}  // namespace mapfw::tokens
