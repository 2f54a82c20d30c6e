#pragma once
// Dense numbering of a grid's free cells: the layout of every distance table.
// Obstacles take no storage, and cells are numbered tile by tile (8x8 cells)
// rather than row by row, so that a cell and its neighbours usually lie in the
// same cache line of a table: PIBT reads five neighbouring entries of each
// agent's table per step, and the BFS frontier is compact in space.
#include <cstdint>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw {

class FreeCells {
 public:
  explicit FreeCells(const Grid& grid);
  int count() const { return static_cast<int>(cells_.size()); }
  int grid_size() const { return static_cast<int>(index_.size()); }
  // Dense index of grid cell v (0 <= v < grid size), or -1 for an obstacle.
  int32_t index(CellId v) const { return index_[v]; }
  CellId cell(int32_t dense) const { return cells_[dense]; }
  // The free neighbours of a dense cell as dense indices, then sentinel() up to
  // four entries: a table keeps one extra entry there that reads as known, so a
  // BFS loops over all four without a branch on the degree.
  const int32_t* neighbors(int32_t dense) const { return &neighbors_[static_cast<size_t>(dense) * 4]; }
  int32_t sentinel() const { return count(); }

  static constexpr int kTile = 8;

 private:
  std::vector<int32_t> index_;
  std::vector<CellId> cells_;
  std::vector<int32_t> neighbors_;
};

}  // namespace mapfw
