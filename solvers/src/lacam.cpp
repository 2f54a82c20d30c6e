// LaCAM* driver: distance tables, one worker per thread, result assembly.
//
// Each worker runs a LaCAM* search until some solution is known. Then it
// alternates short slices of the anytime LaCAM* search (which alone can prove
// optimality, and improves slowly) with slices of LNS refinement on the best
// plan known to all workers (which improves fast). The best plan is shared.
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "lacam_search.hpp"
#include "lns_refiner.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw {
namespace {

// Slice lengths of the anytime phase: 1/5 of the time for the search. With an
// iteration limit (reproducible runs) slices are counted instead of timed.
constexpr double kSearchSliceMs = 10.0;
constexpr double kRefineSliceMs = 40.0;
constexpr long kSearchSliceSteps = 100;
constexpr long kRefineSliceRounds = 50;

struct Worker {
  std::unique_ptr<lacam::Search> search;
  std::unique_ptr<lns::Refiner> refiner;
  lacam::Outcome outcome = lacam::Outcome::Running;
  long refine_rounds = 0;
};

void run_worker(Worker& w, const SolveOptions& options, const Deadline& deadline, lacam::SharedIncumbent& shared) {
  w.outcome = w.search->run(deadline.limit_ms(), true);
  if (w.outcome == lacam::Outcome::Exhausted) shared.stop.store(true);
  if (w.outcome != lacam::Outcome::Stopped || !options.anytime || shared.stop.load()) {
    if (!options.anytime && w.search->found_goal()) shared.stop.store(true);
    return;
  }
  uint64_t seen = 0;
  Solution plan;
  while (!shared.stop.load() && !deadline.expired()) {
    const bool counted = options.max_iterations > 0;
    w.outcome = counted ? w.search->run(deadline.limit_ms(), false, kSearchSliceSteps)
                        : w.search->run(deadline.elapsed_ms() + kSearchSliceMs, false);
    if (w.outcome == lacam::Outcome::Exhausted) {
      shared.stop.store(true);  // optimal (for sum-of-loss): nothing left to refine
      return;
    }
    if (w.outcome != lacam::Outcome::Running) return;
    // Continue from the best plan of all workers when it beats our own.
    if (shared.fetch_if_newer(seen, plan) && (!w.refiner->loaded() || shared.best_value() < w.refiner->cost())) {
      w.refiner->load(plan);
    }
    const double until = counted ? deadline.limit_ms() : deadline.elapsed_ms() + kRefineSliceMs;
    bool improved = false;
    for (long round = 0; deadline.elapsed_ms() < std::min(until, deadline.limit_ms()) && !shared.stop.load() &&
                         (!counted || round < kRefineSliceRounds);
         ++round) {
      improved |= w.refiner->step();
      ++w.refine_rounds;
    }
    if (improved) shared.offer(w.refiner->solution(), w.refiner->cost(), deadline.elapsed_ms(), false);
  }
}

}  // namespace

SolveResult solve_lacam(const Grid& grid, const Instance& inst, const SolveOptions& options) {
  const Deadline deadline(options.time_limit_ms, options.cpu_clock, std::max(1, options.threads));
  SolveResult result;
  const AgentDistances dist(grid, inst);
  const Adjacency adjacency(grid);
  long soc_lb = 0;
  int makespan_lb = 0;
  if (!dist.lower_bounds(inst, deadline, soc_lb, makespan_lb)) {
    finish_result(grid, inst, deadline.elapsed_ms(), 0, 0, result);  // budget spent on distances
    return result;
  }

  lacam::SharedIncumbent shared;
  const int threads = std::max(1, options.threads);
  std::vector<Worker> workers(threads);
  for (int k = 0; k < threads; ++k) {
    // Worker 0 uses the caller's seed, so one thread reproduces a single search.
    const uint64_t seed = k == 0 ? options.seed : Rng::derive(options.seed, 1000 + k);
    workers[k].search = std::make_unique<lacam::Search>(grid, inst, dist, adjacency, options, seed, deadline, shared);
    workers[k].refiner =
        std::make_unique<lns::Refiner>(grid, inst, dist, adjacency, options.objective, Rng::derive(seed, 77));
  }
  if (threads == 1) {
    run_worker(workers[0], options, deadline, shared);
  } else {
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k) pool.emplace_back(run_worker, std::ref(workers[k]), std::cref(options),
                                                        std::cref(deadline), std::ref(shared));
    for (auto& t : pool) t.join();
  }

  if (std::getenv("MAPFW_SOLVER_DEBUG") != nullptr) {
    for (const Worker& w : workers) {
      std::fprintf(stderr, "lacam worker: %ld search iterations, %ld refine rounds, %ld improving, refiner cost %ld\n",
                   w.search->iterations(), w.refine_rounds, w.refiner->improvements(), w.refiner->cost());
    }
  }
  bool exhausted = false;
  for (const Worker& w : workers) {
    result.iterations += w.search->iterations();
    exhausted = exhausted || w.outcome == lacam::Outcome::Exhausted;
  }
  result.solution = shared.take();
  if (!result.solution.empty()) {
    result.status = "solved";
    result.optimal = exhausted;
    result.time_first_ms = shared.first_ms();
  } else {
    result.status = exhausted ? "no solution" : "timeout";
  }
  const double elapsed = deadline.elapsed_ms();
  workers.clear();  // free the search graphs before validating
  finish_result(grid, inst, elapsed, soc_lb, makespan_lb, result);
  return result;
}

}  // namespace mapfw
