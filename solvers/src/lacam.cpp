// LaCAM* driver: distance tables, one search per thread, result assembly.
#include <thread>

#include "lacam_search.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw {

SolveResult solve_lacam(const Grid& grid, const Instance& inst, const SolveOptions& options) {
  const Deadline deadline(options.time_limit_ms);
  SolveResult result;
  const AgentDistances dist(grid, inst);
  const Adjacency adjacency(grid);
  const long soc_lb = dist.soc_lower_bound(inst);
  const int makespan_lb = dist.makespan_lower_bound(inst);

  lacam::SharedIncumbent shared;
  const int threads = std::max(1, options.threads);
  std::vector<std::unique_ptr<lacam::Search>> searches;
  for (int k = 0; k < threads; ++k) {
    // Thread 0 uses the caller's seed, so one thread reproduces a single search.
    const uint64_t seed = k == 0 ? options.seed : Rng::derive(options.seed, 1000 + k);
    searches.push_back(std::make_unique<lacam::Search>(grid, inst, dist, adjacency, options, seed, deadline, shared));
  }
  std::vector<lacam::Outcome> outcomes(threads, lacam::Outcome::Running);
  auto run = [&](int k) {
    outcomes[k] = searches[k]->run();
    // A proof (optimal or infeasible) or the first solution of a non-anytime
    // run ends every search.
    if (outcomes[k] == lacam::Outcome::Exhausted || (!options.anytime && searches[k]->found_goal())) {
      shared.stop.store(true);
    }
  };
  if (threads == 1) {
    run(0);
  } else {
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k) pool.emplace_back(run, k);
    for (auto& t : pool) t.join();
  }

  bool exhausted = false;
  for (int k = 0; k < threads; ++k) {
    result.iterations += searches[k]->iterations();
    exhausted = exhausted || outcomes[k] == lacam::Outcome::Exhausted;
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
  searches.clear();  // free the search graphs before validating
  finish_result(grid, inst, elapsed, soc_lb, makespan_lb, result);
  return result;
}

}  // namespace mapfw
