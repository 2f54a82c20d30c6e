#pragma once
// MovingAI's warehouse maps (`warehouse-C-R-L-H-W.map`, e.g. warehouse-10-20-10-2-1, the maps of lacam3's
// benchmark rows), not POGEMA's warehouse of the benchmark suites (generate_warehouse in generators.hpp).
#include <string>

#include "mapfw/core/grid.hpp"

namespace mapfw {

// The five numbers of the MovingAI name, in its order.
struct MovingAIWarehouseParams {
  int shelf_columns = 10;   // C: shelf blocks per row
  int shelf_rows = 20;      // R: rows of shelf blocks
  int shelf_length = 10;    // L: cells of a block, left to right
  int shelf_height = 2;     // H: cells of a block, top to bottom
  int corridor_width = 1;   // W: corridors between and around the blocks
};

// The layout read off the two maps MovingAI ships (reproduced byte for byte, tested): a one-cell border of
// obstacles, an open margin of floor(2.5 C) columns left and right of the shelf block, W-wide corridors
// between the blocks and above and below them. Deterministic: there is no seed. Throws
// std::invalid_argument for a number below 1 or a map over 10^8 cells.
Grid generate_movingai_warehouse(const MovingAIWarehouseParams& params);

// "warehouse-C-R-L-H-W", MovingAI's name (the shipped file's stem).
std::string movingai_warehouse_name(const MovingAIWarehouseParams& params);

}  // namespace mapfw
