#pragma once
// One step of PIBT with the swap extension (reference/lacam.md §4): fills the
// next configuration from the current one, agents in priority order, with
// priority inheritance and backtracking. It is the configuration generator of
// LaCAM* and the engine of the one-shot PIBT solver and the PIBT policy.
// Scratch arrays are allocated once; one call does not allocate.
#include <array>
#include <cstdint>
#include <vector>

#include "mapfw/core/plan.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/agent_distances.hpp"

namespace mapfw::solvers {

// Free 4-neighbours of every cell, flat, for the solvers' hot loops.
class Adjacency {
 public:
  explicit Adjacency(const Grid& grid);
  int degree(CellId v) const { return degree_[v]; }
  const CellId* begin(CellId v) const { return &neighbors_[static_cast<size_t>(v) * 4]; }
  const CellId* end(CellId v) const { return begin(v) + degree_[v]; }

 private:
  std::vector<CellId> neighbors_;
  std::vector<uint8_t> degree_;
};

class Guidance;

class PibtStep {
 public:
  PibtStep(const Grid& grid, const Adjacency& adjacency, const std::vector<CellId>& goals,
           const AgentDistances& dist, uint64_t seed, bool swap);

  // `to` holds kNoCell for free agents and a cell for agents constrained to it.
  // Agents with from[i] == kNoCell are absent (they left the map) and are skipped.
  // Plans every free agent in `order` (highest priority first). Returns false
  // when the constraints clash or a top-level agent cannot move; on success
  // `to` is a collision-free successor of `from` (no vertex or swap conflict).
  bool generate(const Config& from, Config& to, const std::vector<int>& order);
  // With guidance, an agent on its guide path tries the path's next cell first.
  void set_guidance(const Guidance* guidance) { guidance_ = guidance; }
  // With action scores (5 per agent in Action order, kWait..kRight; higher is
  // preferred), every agent tries its moves in the order of its own scores
  // instead of by distance to its goal: a learned policy's preferences become a
  // conflict-free joint move (the collision shield). nullptr turns it off; the
  // array must live until the next generate() that uses it.
  void set_action_scores(const float* scores) { action_scores_ = scores; }

 private:
  static constexpr int32_t kNone = -1;
  bool plan_agent(int i, const Config& from, Config& to);
  // Orders the first `count` candidates by distance to agent i's goal plus a random tie-breaker.
  void sort_by_distance(int i, std::array<CellId, 5>& cand, int count);
  int swap_partner(int i, const std::array<CellId, 5>& cand, const Config& from, const Config& to) const;
  bool swap_required(int pusher, int puller, CellId v_pusher, CellId v_puller) const;
  bool swap_possible(CellId v_pusher, CellId v_puller) const;
  // Exits of `v` when coming from `from`: neighbours other than `from`, not
  // counting dead ends held by an agent resting on its goal. `exit` gets one of them.
  int exits(CellId v, CellId from, CellId& exit) const;
  bool conflict_free(const Config& from, const Config& to);
  void prefetch_tables(int i, const Config& from, const Config& to) const;

  const Grid& grid_;
  const Adjacency& adj_;
  const std::vector<CellId>& goals_;
  const AgentDistances& dist_;
  Rng rng_;
  bool swap_;
  const Guidance* guidance_ = nullptr;
  const float* action_scores_ = nullptr;
  std::vector<int32_t> occupied_now_, occupied_next_;
};

}  // namespace mapfw::solvers
