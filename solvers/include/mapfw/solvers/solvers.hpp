#pragma once
// Entry points of the centralised solvers. Each call starts its own clock;
// the time limit covers everything, distance tables included. Every solved
// result has passed mapfw::validate_solution.
#include <memory>
#include <string>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/solvers/solve_types.hpp"

namespace mapfw::solvers {

// PIBT with swap, run step by step until every agent stands on its goal
// (incomplete: may end with "no solution" at the step limit).
SolveResult solve_pibt(const Grid& grid, const Instance& inst, const SolveOptions& options);
// LaCAM*: complete, anytime, eventually optimal for sum-of-loss. Its distance tables come from
// `distances` (a cache of `grid`, e.g. shared with the tokenizer of the same episode), by
// default from a cache of its own.
SolveResult solve_lacam(const Grid& grid, const Instance& inst, const SolveOptions& options,
                        std::shared_ptr<DistanceCache> distances = nullptr);
// Dispatch by name ("pibt" or "lacam"); throws std::invalid_argument otherwise.
SolveResult solve(const std::string& solver, const Grid& grid, const Instance& inst, const SolveOptions& options);
const std::vector<std::string>& solver_names();

// Fills cost, lower bounds and total time, and checks the plan with the
// validator (throws std::logic_error on an invalid plan: that is a solver bug).
void finish_result(const Grid& grid, const Instance& inst, double elapsed_ms, long soc_lb, int makespan_lb,
                   SolveResult& result);

}  // namespace mapfw::solvers
