#pragma once
// Plans (solutions of centralised solvers) as a sequence of configurations, the
// validator, plan costs, and the two plan file formats:
//  - lacam3's: `key=value` header lines, then `solution=` and one line per
//    timestep `t:(x,y),(x,y),...` with x = column, y = row;
//  - JSON: a list of per-agent paths `[[[row,col],...],...]`.
#include <iosfwd>
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"
#include "mapfw/core/instance.hpp"

namespace mapfw {

using Config = std::vector<CellId>;     // one cell per agent at one timestep
using Solution = std::vector<Config>;   // solution[t][agent]

struct Violation {
  enum class Kind { Empty, WrongAgentCount, StartMismatch, GoalMismatch, Obstacle, NotAdjacent, VertexConflict, SwapConflict };
  Kind kind;
  int agent = -1, other = -1;
  int time = -1;
  CellId cell = kNoCell;
  std::string message;  // human readable, with (row, col) coordinates
};

// Checks start/goal match, moves along free 4-neighbours or waits, no vertex and
// no swap conflicts. Returns at most `max_violations` violations (none = valid).
std::vector<Violation> validate_solution(const Grid& grid, const Instance& inst, const Solution& sol,
                                         size_t max_violations = 20);

struct PlanCost {
  long soc = 0;           // sum over agents of the last time it arrives at its goal and stays
  long sum_of_loss = 0;   // sum over agents of the timesteps at which it is not at its goal
  int makespan = 0;
};
PlanCost plan_cost(const Instance& inst, const Solution& sol);

// Per-agent paths <-> configurations (paths of unequal length are padded with their last cell).
Solution paths_to_solution(const std::vector<std::vector<CellId>>& paths);
std::vector<std::vector<CellId>> solution_to_paths(const Solution& sol, int agents);

struct PlanFileHeader {
  std::vector<std::pair<std::string, std::string>> fields;  // written before `solution=`
};
void write_lacam_plan(const Grid& grid, const Solution& sol, std::ostream& out, const PlanFileHeader& header = {});
// Reads either format (detected by the first non-space character).
Solution read_plan(const Grid& grid, const std::string& path);
Solution parse_plan(const Grid& grid, std::istream& in, const std::string& source);

}  // namespace mapfw
