#pragma once
// Large-neighbourhood search on a complete plan (MAPF-LNS, Li et al. IJCAI-21;
// lacam3's iterative refinement): remove the paths of a few agents, replan them
// one by one with SIPP around everybody else (reservations.hpp), keep the new paths when
// the objective does not get worse. Neighbourhoods: uniformly random agents, or
// one much-delayed agent with the agents met along its path; chosen adaptively.
#include <vector>

#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/solve_types.hpp"
#include "reservations.hpp"

namespace mapfw::lns {

// Where the refiner's time goes (printed with MAPFW_SOLVER_DEBUG).
struct RefinerStats {
  long rounds = 0, accepted = 0, improved = 0;
  long plans = 0, failed_plans = 0;  // SIPP calls, and those that found no path
  long kept_old = 0;                 // failed calls whose agent kept its old path
  long expansions = 0, failed_expansions = 0;
};

class Refiner {
 public:
  Refiner(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
          Objective objective, uint64_t seed);
  void load(const Solution& plan);
  bool loaded() const { return !paths_.empty(); }
  long cost() const { return total_; }  // objective value of the current plan
  // One destroy-and-repair round; true if the objective strictly improved.
  bool step();
  Solution solution() const;
  long improvements() const { return stats_.improved; }
  const RefinerStats& stats() const { return stats_; }

 private:
  long path_cost(int agent, const Path& p) const;
  void pick_random(int k, std::vector<int>& out);
  void pick_around_delayed(int k, std::vector<int>& out);

  const Instance& inst_;
  const AgentDistances& dist_;
  const Adjacency& adj_;
  Objective objective_;
  Rng rng_;
  int n_;
  Reservations res_;
  SafeIntervalPlanner planner_;
  std::vector<Path> paths_;
  std::vector<long> costs_;
  std::vector<int> lower_bounds_;
  long total_ = 0;
  RefinerStats stats_;
  double weights_[2] = {1.0, 1.0};  // adaptive choice between the two neighbourhoods
  std::vector<uint8_t> in_set_;
};

}  // namespace mapfw::lns
