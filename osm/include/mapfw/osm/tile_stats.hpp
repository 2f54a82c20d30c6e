#pragma once
// Measures of one tile, the filter that keeps or drops it, and the score that
// ranks kept tiles (the authors' release, reference/mapf-world-release.md §6).
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw::osm {

// Cell count of each 4-connected free component, indexed by Grid::components() label.
std::vector<int> component_sizes(const Grid& grid);
// Label of the largest free component, -1 when the grid has no free cell.
int largest_component(const Grid& grid);

struct TileStats {
  double free_ratio = 0;  // free cells / all cells
  double lcc_share = 0;   // largest 4-connected component / free cells
  double coverage = 0;    // share of the 8 x 8 blocks with more than 2 % free cells
  double balance = 0;     // max(0, 1 - |free_ratio - 0.45| / 0.25)
  int components = 0;
  int junctions = 0;      // skeleton branch points (connected groups of them)
  double score = 0;       // 4 lcc + 3 coverage + 2 balance + 0.8 ln(1 + junctions) - 0.05 (components - 1)
};
TileStats measure_tile(const Grid& tile);

struct TileFilter {
  double min_free = 0.30, max_free = 0.95;
  double min_lcc = 0.90;
  double min_coverage = 0.0;
};
// Empty when the tile passes; otherwise the first failed test, e.g. "free_ratio<0.30".
std::string reject_reason(const TileStats& stats, const TileFilter& filter);

// Skeleton (Zhang-Suen thinning of the free cells) branch points: connected
// groups of skeleton cells with 3 or more skeleton 8-neighbours.
int count_junctions(const Grid& tile);

}  // namespace mapfw::osm
