#pragma once
// Options and results shared by the centralised solvers (PIBT, LaCAM*).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mapfw/core/plan.hpp"

namespace mapfw::solvers {

enum class Objective { SumOfCosts, SumOfLoss };

struct SolveOptions {
  // Wall-clock budget for the whole call, preprocessing (distance tables) included.
  double time_limit_ms = 1000.0;
  uint64_t seed = 0;
  // Threads > 1 run cooperating LaCAM* searches with different seeds that graft
  // each other's best plans (see docs/solvers.md). PIBT ignores it.
  int threads = 1;
  Objective objective = Objective::SumOfCosts;
  // LaCAM*: PIBT samples per successor generation (best of K kept); 0 = automatic.
  int pibt_samples = 0;
  // LaCAM*: false stops at the first solution (plain LaCAM with swap).
  bool anytime = true;
  // LaCAM*: space-utilisation guide paths for PIBT (worker 0 and every even
  // worker; odd workers search without, for diversity). See guidance.hpp.
  bool guidance = true;
  // LaCAM*: stop after this many high-level iterations per search thread
  // (0 = no limit). With one thread this makes anytime runs reproducible,
  // independent of the machine's speed.
  long max_iterations = 0;
  // Measure the budget and the reported times in process CPU time / threads
  // instead of wall time (for benchmarks on a loaded machine; see deadline.hpp).
  bool cpu_clock = false;
  // The clock of the budget and the reported times, replacing both of the
  // above where set (see Deadline::Clock): lets a test drive the budget.
  std::function<double()> clock;
  // One-shot PIBT: give up after this many steps (0 = automatic from the map size).
  int max_steps = 0;
  // LaCAM*: called with every plan better than the one before (the first solution, then each
  // improvement): its objective value, the time since the call began, and the lower bound. From
  // a search thread, one call at a time (e.g. `mapfw solve`'s progress on a terminal).
  std::function<void(long value, double at_ms, long lower_bound)> on_improvement;
};

// Where one LNS refiner's rounds went (solvers/src/lns_refiner.cpp).
struct RefinerStats {
  long rounds = 0, accepted = 0, improved = 0;
  long plans = 0, failed_plans = 0;  // single-agent planner (SIPP or layered) calls, and those that found no path
  long kept_old = 0;                 // failed calls whose agent kept its old path
  long expansions = 0, failed_expansions = 0;
  long adopted = 0, offered = 0;     // other refiners' rounds applied here / received
  long lost_races = 0;               // own rounds dropped: they clashed with others' commits
  long timed_out = 0;                // rounds dropped at the deadline
  long cut_short = 0;                // rounds given up early: their bound could not be met
  long rejoins = 0;                  // loads of a new common plan
};

// What one LaCAM* worker (one search thread) did.
struct WorkerStats {
  long iterations = 0;           // high-level search iterations, those of a replaced search included
  int guidance_passes = 0;       // of its guide paths at the end (0: it searched without)
  long guidance_collisions = 0;
  RefinerStats refiner;
  long refiner_cost = 0;         // objective value of the refiner's plan at the end
  // The refiner's adaptive weights at the end: neighbourhood kinds, sizes, caps, agent orders.
  std::vector<double> kind_weights, size_weights, cap_weights, order_weights;
};

// The best known plan got better: its objective value, when (ms from the start of the call), found by a search or by the LNS.
struct Improvement {
  long value = 0;
  double at_ms = 0;
  bool from_search = false;
};

// LaCAM*'s search statistics, one entry per worker (empty for PIBT).
struct SearchStats {
  std::vector<WorkerStats> workers;
  std::vector<Improvement> improvements;  // in the order they happened
};

struct SolveResult {
  // "solved", "no solution" (proved: the search space is exhausted, or PIBT is
  // stuck for good), or "timeout" (budget spent without a solution).
  std::string status = "timeout";
  bool solved() const { return status == "solved"; }
  // LaCAM*: the plan is optimal, either the search exhausted after a solution
  // (optimal for sum-of-loss) or the plan's objective equals the lower bound
  // (optimal for both; the run then stops early instead of using its budget).
  bool optimal = false;
  Solution solution;     // solution[t][agent]; empty unless solved
  PlanCost cost;
  long soc_lb = 0;       // sum of BFS distances
  int makespan_lb = 0;   // max of BFS distances
  double time_first_ms = -1.0;  // first solution, from the start of the call
  double time_total_ms = 0.0;
  long iterations = 0;   // LaCAM*: high-level iterations (all threads); PIBT: steps
  SearchStats stats;
};

}  // namespace mapfw::solvers
