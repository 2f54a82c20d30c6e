#pragma once
// Large-neighbourhood search on a complete plan (MAPF-LNS, Li et al. IJCAI-21;
// lacam3's iterative refinement): remove the paths of a few agents, replan them
// one by one with SIPP around everybody else (sipp.hpp, reservations.hpp), keep the new paths when
// the objective does not get worse. Neighbourhoods: uniformly random agents, or
// one much-delayed agent with the agents met along its path; chosen adaptively.
#include <vector>

#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/solve_types.hpp"
#include "lns_adaptive.hpp"
#include "layered_planner.hpp"
#include "lns_exchange.hpp"
#include "reservations.hpp"
#include "sipp.hpp"

namespace mapfw::solvers::lns {

// Its counters are RefinerStats (solve_types.hpp): SolveResult::stats carries them.
class Refiner {
 public:
  Refiner(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
          Objective objective, uint64_t seed);
  void load(const Solution& plan);
  bool loaded() const { return !paths_.empty(); }
  long cost() const { return total_; }  // objective value of the current plan
  // Refines the exchange's common plan together with the other refiners
  // attached to it (see lns_exchange.hpp) instead of plans given by load().
  void attach(Exchange* exchange, int id) {
    exchange_ = exchange;
    id_ = id;
  }
  // Rounds stop when this deadline passes (checked inside SIPP too): the round
  // in progress is dropped and the agents keep their old paths.
  void set_deadline(const Deadline* deadline) { deadline_ = deadline; }
  // Brings this copy to the exchange's common plan (step() does it first).
  void sync();
  // One destroy-and-repair round (after applying the other refiners' news);
  // true if the objective strictly improved (by this round or by the news).
  bool step();
  Solution solution() const;
  long improvements() const { return stats_.improved; }
  // Current weights of the adaptive choices (for the debug line).
  const AdaptiveChoice& methods() const { return methods_; }
  const AdaptiveChoice& sizes() const { return sizes_; }
  const AdaptiveChoice& caps() const { return caps_; }
  const AdaptiveChoice& orders() const { return orders_; }  // random, most delayed first
  const RefinerStats& stats() const { return stats_; }

 private:
  long path_cost(int agent, const Path& p) const;
  // One agent's best path around everybody reserved, arriving by max_arrival
  // (SIPP with the expansion cap, or on small maps the layered planner);
  // `work` gets its expansions or steps.
  Path plan_agent(int agent, int max_arrival, long cap, long& work, bool& timed_out);
  long delay(int agent) const { return costs_[agent] - lower_bounds_[agent]; }
  // Gives `agents` the `paths` if they all fit (and, with only_if_not_worse,
  // cost no more than the current ones); otherwise changes nothing.
  bool replace(const std::vector<int>& agents, const std::vector<Path>& paths, bool only_if_not_worse);
  // Brings this copy to the common plan (caller holds the exchange's mutex).
  void sync_locked();
  void apply_others_locked(size_t until);
  // Publishes an accepted round (the set's paths now in paths_, the previous
  // ones in old_paths); false if it clashed with a concurrent commit and was undone.
  bool commit(const std::vector<int>& set, const std::vector<Path>& old_paths, long cost_change);
  // Neighbourhoods (lns_neighbourhoods.cpp); each adds agents to `out` up to k.
  enum Order { kRandomOrder = 0, kMostDelayedFirst = 1 };
  enum Method { kRandom = 0, kAroundDelayed = 1, kAtIntersection = 2, kGoalBlockers = 3, kMethods = 4 };
  bool take(int agent, std::vector<int>& out);
  void pick_random(int k, std::vector<int>& out);
  void pick_around_delayed(int k, std::vector<int>& out);
  void pick_at_intersection(int k, std::vector<int>& out);
  void pick_goal_blockers(int k, std::vector<int>& out);  // lns_goal_blockers.cpp

  const Instance& inst_;
  const AgentDistances& dist_;
  const Adjacency& adj_;
  Objective objective_;
  Rng rng_;
  int n_;
  Reservations res_;
  SafeIntervalPlanner planner_;
  LayeredPlanner layered_;  // used instead of SIPP on small maps (res_.layered())
  std::vector<Path> paths_;
  std::vector<long> costs_;
  std::vector<int> lower_bounds_;
  long total_ = 0;
  RefinerStats stats_;
  std::vector<uint8_t> in_set_;
  std::vector<uint32_t> bfs_seen_;
  AdaptiveChoice methods_, sizes_, caps_, orders_;
  std::vector<CellId> intersections_;  // free cells with 3 or more neighbours
  std::vector<CellId> bfs_queue_;
  std::vector<std::pair<int, int>> visits_scratch_;  // (time, agent)
  uint32_t bfs_stamp_ = 0;
  Exchange* exchange_ = nullptr;
  const Deadline* deadline_ = nullptr;
  int id_ = 0;
  uint64_t epoch_ = 0;  // of the common plan this copy follows (0: none yet)
  size_t seen_ = 0;     // deltas before this sequence number are applied here
};

}  // namespace mapfw::solvers::lns
