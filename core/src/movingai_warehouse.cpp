// MovingAI warehouse maps: shelf blocks in a grid with corridors, a margin and a border (see the header).
#include "mapfw/core/movingai_warehouse.hpp"

#include <stdexcept>

namespace mapfw {

Grid generate_movingai_warehouse(const MovingAIWarehouseParams& p) {
  const int numbers[] = {p.shelf_columns, p.shelf_rows, p.shelf_length, p.shelf_height, p.corridor_width};
  for (int v : numbers)
    if (v < 1 || v > 100000)
      throw std::invalid_argument("warehouse " + movingai_warehouse_name(p) + ": every number must be 1..100000");
  // The margin beside the block is 2.5 C rounded down in both shipped maps (25 for C = 10, 50 for C = 20).
  const long margin = p.shelf_columns * 5L / 2;
  const long inner_cols = 2 * margin + static_cast<long>(p.shelf_columns) * p.shelf_length +
                          static_cast<long>(p.shelf_columns - 1) * p.corridor_width;
  const long inner_rows = static_cast<long>(p.shelf_rows) * p.shelf_height +
                          static_cast<long>(p.shelf_rows + 1) * p.corridor_width;
  if (inner_rows + 2 > 100'000'000L / (inner_cols + 2))  // divided, so that the product cannot overflow
    throw std::invalid_argument("warehouse " + movingai_warehouse_name(p) + " would have over 10^8 cells");
  const int rows = static_cast<int>(inner_rows + 2), cols = static_cast<int>(inner_cols + 2);
  std::vector<uint8_t> free(static_cast<size_t>(rows) * cols, 0);
  for (int r = 1; r < rows - 1; ++r)  // everything inside the border is floor ...
    for (int c = 1; c < cols - 1; ++c) free[static_cast<size_t>(r) * cols + c] = 1;
  for (int shelf_row = 0; shelf_row < p.shelf_rows; ++shelf_row) {  // ... except the shelves
    const int top = 1 + p.corridor_width + shelf_row * (p.shelf_height + p.corridor_width);
    for (int shelf_col = 0; shelf_col < p.shelf_columns; ++shelf_col) {
      const int left = 1 + static_cast<int>(margin) + shelf_col * (p.shelf_length + p.corridor_width);
      for (int r = top; r < top + p.shelf_height; ++r)
        for (int c = left; c < left + p.shelf_length; ++c) free[static_cast<size_t>(r) * cols + c] = 0;
    }
  }
  return Grid(rows, cols, std::move(free));
}

std::string movingai_warehouse_name(const MovingAIWarehouseParams& p) {
  return "warehouse-" + std::to_string(p.shelf_columns) + "-" + std::to_string(p.shelf_rows) + "-" +
         std::to_string(p.shelf_length) + "-" + std::to_string(p.shelf_height) + "-" + std::to_string(p.corridor_width);
}

}  // namespace mapfw
