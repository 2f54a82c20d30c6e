#include "mapfw/solvers/solvers.hpp"

#include <stdexcept>

namespace mapfw::solvers {

const std::vector<std::string>& solver_names() {
  static const std::vector<std::string> names = {"lacam", "pibt"};
  return names;
}

SolveResult solve(const std::string& solver, const Grid& grid, const Instance& inst, const SolveOptions& options) {
  if (solver == "lacam") return solve_lacam(grid, inst, options);
  if (solver == "pibt") return solve_pibt(grid, inst, options);
  throw std::invalid_argument("unknown solver '" + solver + "' (expected lacam or pibt)");
}

void finish_result(const Grid& grid, const Instance& inst, double elapsed_ms, long soc_lb, int makespan_lb,
                   SolveResult& result) {
  result.soc_lb = soc_lb;
  result.makespan_lb = makespan_lb;
  result.time_total_ms = elapsed_ms;
  if (!result.solved()) {
    result.solution.clear();
    result.cost = {};
    return;
  }
  const auto violations = validate_solution(grid, inst, result.solution, 1);
  if (!violations.empty()) {
    throw std::logic_error("solver produced an invalid plan: " + violations.front().message);
  }
  result.cost = plan_cost(inst, result.solution);
}

}  // namespace mapfw::solvers
