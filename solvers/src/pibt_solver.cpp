// One-shot PIBT: repeat the one-step planner until all agents rest on their goals.
#include <algorithm>

#include "mapfw/solvers/deadline.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "mapfw/solvers/priorities.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::solvers {

SolveResult solve_pibt(const Grid& grid, const Instance& inst, const SolveOptions& options) {
  const Deadline deadline(options.time_limit_ms, options.cpu_clock, 1, options.clock);
  SolveResult result;
  const AgentDistances dist(grid, inst);
  const Adjacency adjacency(grid);
  PibtStep step(grid, adjacency, inst.goals, dist, options.seed, /*swap=*/true);
  long soc_lb = 0;
  int makespan_lb = 0;
  if (!dist.lower_bounds(inst, deadline, soc_lb, makespan_lb)) {
    finish_result(grid, inst, deadline.elapsed_ms(), 0, 0, result);  // budget spent on distances
    return result;
  }
  Priorities priorities(grid, inst, dist);
  // PIBT only guarantees that each agent reaches its goal at some time, not all
  // at once; without progress it would loop forever, hence a step limit.
  const int max_steps =
      options.max_steps > 0 ? options.max_steps : std::max(1024, 4 * makespan_lb + 8 * (grid.rows() + grid.cols()));

  Solution plan{inst.starts};
  std::vector<int> order;
  priorities.sorted_order(order);
  Config next(inst.size());
  auto all_on_goal = [&](const Config& c) { return c == inst.goals; };
  result.status = "no solution";
  while (!all_on_goal(plan.back())) {
    if (deadline.expired()) {
      result.status = "timeout";
      break;
    }
    if (static_cast<int>(plan.size()) > max_steps) break;
    std::fill(next.begin(), next.end(), kNoCell);
    if (!step.generate(plan.back(), next, order)) break;  // cannot happen without constraints
    plan.push_back(next);
    priorities.advance(next, inst.goals, order);  // the next step's order, by a merge
    ++result.iterations;
  }
  if (all_on_goal(plan.back())) {
    result.status = "solved";
    result.solution = std::move(plan);
    result.time_first_ms = deadline.elapsed_ms();
  }
  finish_result(grid, inst, deadline.elapsed_ms(), soc_lb, makespan_lb, result);
  return result;
}

}  // namespace mapfw::solvers
