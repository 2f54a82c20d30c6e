#pragma once
// A named map as POGEMA's ASCII format describes it: the grid plus optional
// start/target pools (`@ $ !`) or fixed per-agent starts and targets (letters).
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw {

struct MapSpec {
  std::string name;
  Grid grid;
  // Filled when the ASCII map holds any of `@ $ !` (reference/pogema.md §1.3):
  // starts are drawn only from start_pool, goals only from target_pool.
  bool has_pools = false;
  std::vector<CellId> start_pool, target_pool;
  // Filled from letters a-z (starts) and A-Z (targets), in alphabetical agent order.
  std::vector<CellId> fixed_starts, fixed_targets;
};

}  // namespace mapfw
