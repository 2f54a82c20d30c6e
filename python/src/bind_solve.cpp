// The expert (solvers): LaCAM* and PIBT on one instance, the GIL released and Ctrl-C
// honoured (the solver's deadline clock reads the interrupt flag).
#include <pybind11/stl.h>

#include <chrono>
#include <limits>

#include "common.hpp"
#include "interrupt.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::python {
namespace {

solvers::Objective objective_of(const std::string& name) {
  // The CLI's --objective spellings (app/commands/solve_common.hpp:parse_objective).
  if (name == "soc") return solvers::Objective::SumOfCosts;
  if (name == "sum-of-loss" || name == "sol") return solvers::Objective::SumOfLoss;
  throw py::value_error("--objective: expected soc or sum-of-loss, got '" + name + "'");
}

// Paths as (agents, T+1, 2) int32 (row, col): path[i][t] is agent i's cell at time t.
py::array_t<int32_t> paths_array(const Grid& grid, const Solution& sol, int agents) {
  const size_t steps = sol.size();
  std::vector<int32_t> out(static_cast<size_t>(agents) * steps * 2);
  for (size_t t = 0; t < steps; ++t)
    for (int i = 0; i < agents; ++i) {
      const Cell c = grid.cell(sol[t][i]);
      const size_t at = (static_cast<size_t>(i) * steps + t) * 2;
      out[at] = c.row;
      out[at + 1] = c.col;
    }
  return to_numpy(std::move(out), {agents, static_cast<py::ssize_t>(steps), 2});
}

py::dict solve(const MapPtr& map, const py::handle& starts, const py::handle& goals, const std::string& solver,
               double time_limit_ms, int threads, uint64_t seed, const std::string& objective, bool first_only,
               long max_iterations, int samples) {
  if (solver != "lacam" && solver != "pibt")
    throw py::value_error("--solver: expected lacam (anytime, complete) or pibt, got '" + solver + "'");
  if (time_limit_ms <= 0) throw py::value_error("time_limit_ms: must be positive");
  if (threads < 1) throw py::value_error("threads: must be at least 1");
  if (max_iterations < 0) throw py::value_error("max_iterations: must be >= 0 (0: no limit)");
  const Instance inst = instance_from_arrays(map->grid(), starts, goals, "solve");
  solvers::SolveOptions opt;
  opt.time_limit_ms = time_limit_ms;
  opt.seed = seed;
  opt.threads = threads;
  opt.pibt_samples = samples;
  opt.anytime = !first_only;
  opt.max_iterations = max_iterations;
  opt.objective = objective_of(objective);
  // Wall time, as the solver's own clock, until Ctrl-C: then the budget is spent at once.
  opt.clock = [] {
    if (InterruptScope::interrupted()) return std::numeric_limits<double>::infinity();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  solvers::SolveResult r;
  InterruptScope interrupt;
  {
    py::gil_scoped_release release;
    r = solver == "lacam" ? solvers::solve_lacam(map->grid(), inst, opt, map->distances())
                          : solvers::solve_pibt(map->grid(), inst, opt);
  }
  interrupt.finish();
  py::dict d;
  d["status"] = r.status;
  d["solved"] = r.solved();
  d["optimal"] = r.optimal;
  d["paths"] = r.solved() ? paths_array(map->grid(), r.solution, inst.size())
                          : py::array_t<int32_t>(std::vector<py::ssize_t>{inst.size(), 0, 2});
  d["soc"] = r.cost.soc;
  d["makespan"] = r.cost.makespan;
  d["sum_of_loss"] = r.cost.sum_of_loss;
  d["soc_lb"] = r.soc_lb;
  d["makespan_lb"] = r.makespan_lb;
  d["time_first_ms"] = r.time_first_ms;
  d["time_total_ms"] = r.time_total_ms;
  d["iterations"] = r.iterations;
  return d;
}

}  // namespace

void bind_solve(py::module_& m) {
  m.def("solve", &solve, py::arg("map"), py::arg("starts"), py::arg("goals"), py::arg("solver") = "lacam",
        py::arg("time_limit_ms") = 1000.0, py::arg("threads") = 1, py::arg("seed") = 0, py::arg("objective") = "soc",
        py::arg("first_only") = false, py::arg("max_iterations") = 0, py::arg("samples") = 0,
        "Solve one instance with LaCAM* (anytime, complete) or PIBT, as `mapfw solve` does. Returns a dict: status "
        "('solved', 'no solution', 'timeout'), solved, optimal, paths ((agents, T+1, 2) int32 (row, col); empty "
        "unless solved), soc, makespan, sum_of_loss, soc_lb, makespan_lb, time_first_ms, time_total_ms, iterations. "
        "max_iterations > 0 bounds LaCAM*'s search (with one thread: the same plan on every machine). Releases the "
        "GIL; Ctrl-C stops the search and raises KeyboardInterrupt.");
  m.def("solver_names", &solvers::solver_names);
}

}  // namespace mapfw::python
