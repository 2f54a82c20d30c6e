#include "mapfw/core/free_cells.hpp"

#include <array>

namespace mapfw {

FreeCells::FreeCells(const Grid& grid) : index_(static_cast<size_t>(grid.size()), -1) {
  cells_.reserve(static_cast<size_t>(grid.free_count()));
  for (int tr = 0; tr < grid.rows(); tr += kTile) {
    for (int tc = 0; tc < grid.cols(); tc += kTile) {
      for (int r = tr; r < tr + kTile && r < grid.rows(); ++r) {
        for (int c = tc; c < tc + kTile && c < grid.cols(); ++c) {
          const CellId v = grid.id(r, c);
          if (!grid.is_free(v)) continue;
          index_[v] = static_cast<int32_t>(cells_.size());
          cells_.push_back(v);
        }
      }
    }
  }
  neighbors_.assign(cells_.size() * 4, sentinel());
  std::array<CellId, 4> out;
  for (size_t d = 0; d < cells_.size(); ++d) {
    const int n = grid.neighbors(cells_[d], out);
    for (int k = 0; k < n; ++k) neighbors_[d * 4 + k] = index_[out[k]];
  }
}

}  // namespace mapfw
